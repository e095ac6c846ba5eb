node: PipelineSequence (Nav2)
source: ros-navigation/navigation2 nav2_behavior_tree/plugins/control/pipeline_sequence.cpp
cases:
  - description: earlier children are re-ticked each tick while a later child runs
    why: >
      Every tick starts at child 0; a RUNNING child before last_child_ticked_ is passed over, one at
      or after it ends the tick. Children are not reset while the pipeline runs.
    xml: |
      <PipelineSequence name="P">
        <ScriptedStatus name="A" pattern="S"/>
        <ScriptedStatus name="B" pattern="RRSS"/>
        <ScriptedStatus name="C" pattern="RS"/>
      </PipelineSequence>
    ticks: 6
    expect:
      - root: RUNNING
        statuses: {P: RUNNING, A: SUCCESS, B: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1}
        absent: [ticks_C]
      - root: RUNNING
        statuses: {P: RUNNING, A: SUCCESS, B: RUNNING}
        blackboard: {ticks_A: 2, ticks_B: 2}
        absent: [ticks_C]
      - root: RUNNING
        statuses: {P: RUNNING, A: SUCCESS, B: SUCCESS, C: RUNNING}
        blackboard: {ticks_A: 3, ticks_B: 3, ticks_C: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 4, ticks_B: 4, ticks_C: 2}

  - description: a failure of an earlier child halts the running later child
    xml: |
      <PipelineSequence name="P">
        <ScriptedStatus name="A" pattern="SF"/>
        <ScriptedStatus name="B" pattern="R"/>
      </PipelineSequence>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {P: RUNNING, A: SUCCESS, B: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1}
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 2, ticks_B: 1, halted_B: 1}

  - description: all children skipped makes the pipeline SKIPPED and it stays IDLE
    why: >
      PipelineSequence::tick never calls setStatus(RUNNING) (unlike BT.CPP's composites), and
      executeTick does not store SKIPPED, so the node keeps the IDLE it had before the tick.
      A SKIPPED root has not completed, so the tick loop goes on, as BT.CPP's
      while (!isStatusCompleted(s)) s = tree.tickExactlyOnce(); nothing changes, so each tick is SKIPPED again.
    xml: |
      <PipelineSequence name="P">
        <ScriptedStatus name="A" pattern="S" _skipIf="true"/>
        <ScriptedStatus name="B" pattern="S" _skipIf="true"/>
      </PipelineSequence>
    ticks: 3
    expect:
      - root: SKIPPED
        statuses: {}
        absent: [ticks_A, ticks_B]
      - root: SKIPPED
        statuses: {}
        absent: [ticks_A, ticks_B]
      - root: SKIPPED
        statuses: {}
        absent: [ticks_A, ticks_B]
