node: KeepRunningUntilFailure
source: include/behaviortree_cpp/decorators/keep_running_until_failure_node.h
cases:
  - description: a success becomes RUNNING, one child tick per tree tick, until the child fails
    why: There is no loop and no wake-up check; SUCCESS is answered with resetChild() and RUNNING.
    xml: |
      <KeepRunningUntilFailure name="K">
        <ScriptedStatus name="A" pattern="SSF"/>
      </KeepRunningUntilFailure>
    ticks: 6
    expect:
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 1}
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 2}
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 3}

  - description: a running child passes RUNNING through
    xml: |
      <KeepRunningUntilFailure name="K">
        <ScriptedStatus name="A" pattern="RSF"/>
      </KeepRunningUntilFailure>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {K: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 2}
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 3}

  - description: a skipped child leaves it RUNNING forever
    why: The SKIPPED case falls to "default" and returns status(), which tick() had set to RUNNING.
    xml: |
      <KeepRunningUntilFailure name="K">
        <ScriptedStatus name="A" pattern="F" _skipIf="true"/>
      </KeepRunningUntilFailure>
    ticks: 2
    expect:
      - root: RUNNING
        statuses: {K: RUNNING}
        absent: [ticks_A]
      - root: RUNNING
        statuses: {K: RUNNING}
        absent: [ticks_A]
