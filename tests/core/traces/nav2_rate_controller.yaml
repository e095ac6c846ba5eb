node: RateController (Nav2)
source: ros-navigation/navigation2 nav2_behavior_tree/plugins/decorator/rate_controller.cpp
cases:
  - description: the child is ticked at most once per period while the controller stays active
    why: >
      hz=4 gives a 250 ms period. The first tick starts the period and ticks the child; SUCCESS
      restarts the period. In between, the controller returns status(), which it has just set to
      RUNNING. PipelineSequence does not reset it, so it stays active (no new first_time_).
    xml: |
      <PipelineSequence name="P">
        <RateController name="RC" hz="4">
          <ScriptedStatus name="A" pattern="S"/>
        </RateController>
        <ScriptedStatus name="B" pattern="R"/>
      </PipelineSequence>
    ticks: 7
    period_ms: 100
    expect:
      - root: RUNNING
        statuses: {P: RUNNING, RC: SUCCESS, B: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1}
      - root: RUNNING
        statuses: {P: RUNNING, RC: RUNNING, B: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 2}
      - root: RUNNING
        statuses: {P: RUNNING, RC: RUNNING, B: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 3}
      - root: RUNNING
        statuses: {P: RUNNING, RC: SUCCESS, B: RUNNING}
        blackboard: {ticks_A: 2, ticks_B: 4}
      - root: RUNNING
        statuses: {P: RUNNING, RC: RUNNING, B: RUNNING}
        blackboard: {ticks_A: 2, ticks_B: 5}
      - root: RUNNING
        statuses: {P: RUNNING, RC: RUNNING, B: RUNNING}
        blackboard: {ticks_A: 2, ticks_B: 6}
      - root: RUNNING
        statuses: {P: RUNNING, RC: SUCCESS, B: RUNNING}
        blackboard: {ticks_A: 3, ticks_B: 7}

  - description: a running child is ticked every tick until it completes
    xml: |
      <RateController name="RC" hz="1">
        <ScriptedStatus name="A" pattern="RRS"/>
      </RateController>
    ticks: 5
    period_ms: 100
    expect:
      - root: RUNNING
        statuses: {RC: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: RUNNING
        statuses: {RC: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 2}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 3}
