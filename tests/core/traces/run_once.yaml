node: RunOnce
source: include/behaviortree_cpp/decorators/run_once_node.h
cases:
  - description: then_skip true (default) runs the child once and is skipped afterwards
    why: >
      After the first completion already_ticked_ is true and tick() returns SKIPPED without ticking
      the child; the Sequence passes over it. already_ticked_ is never cleared, not even by halt.
    xml: |
      <KeepRunningUntilFailure name="K">
        <Sequence name="S">
          <RunOnce name="R1">
            <ScriptedStatus name="A" pattern="S"/>
          </RunOnce>
          <ScriptedStatus name="B" pattern="S"/>
        </Sequence>
      </KeepRunningUntilFailure>
    ticks: 3
    expect:
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1}
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 2}
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 3}

  - description: then_skip false returns the first result forever without ticking the child
    xml: |
      <KeepRunningUntilFailure name="K">
        <ForceSuccess name="FS">
          <RunOnce name="R1" then_skip="false">
            <ScriptedStatus name="A" pattern="FS"/>
          </RunOnce>
        </ForceSuccess>
      </KeepRunningUntilFailure>
    ticks: 3
    expect:
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 1}
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 1}
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 1}

  - description: a running child is ticked until it completes, then skipped
    xml: |
      <KeepRunningUntilFailure name="K">
        <Sequence name="S">
          <RunOnce name="R1">
            <ScriptedStatus name="A" pattern="RS"/>
          </RunOnce>
          <ScriptedStatus name="B" pattern="S"/>
        </Sequence>
      </KeepRunningUntilFailure>
    ticks: 3
    expect:
      - root: RUNNING
        statuses: {K: RUNNING, S: RUNNING, R1: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
        absent: [ticks_B]
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 2, ticks_B: 1}
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 2, ticks_B: 2}
