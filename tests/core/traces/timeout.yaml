node: Timeout
source: src/decorators/timeout_node.cpp
cases:
  - description: the timer expires, halts the running child, and the next tick returns FAILURE
    why: >
      The timer starts at the first tick (t=0 ms) and fires at 250 ms, between the ticks at 200 and
      300 ms; the callback halts the child because it is RUNNING and sets child_halted_, so the tick
      at 300 ms returns FAILURE without ticking the child.
    xml: |
      <Timeout name="T" msec="250">
        <ScriptedStatus name="A" pattern="R"/>
      </Timeout>
    ticks: 8
    period_ms: 100
    expect:
      - root: RUNNING
        statuses: {T: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: RUNNING
        statuses: {T: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 2}
      - root: RUNNING
        statuses: {T: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 3}
        absent: [halted_A]
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 3, halted_A: 1}

  - description: a child that completes in time cancels the timer and its result is returned
    xml: |
      <Timeout name="T" msec="1000">
        <ScriptedStatus name="A" pattern="RRS"/>
      </Timeout>
    ticks: 8
    period_ms: 100
    expect:
      - root: RUNNING
        statuses: {T: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: RUNNING
        statuses: {T: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 2}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 3}
        absent: [halted_A]

  - description: after expiring, the next tick starts a new timer
    why: >
      timeout_started_ is cleared when FAILURE is returned, so the tick at 300 ms starts a new timer
      (deadline 450 ms) and ticks the child, which restarts because it was halted.
    xml: |
      <KeepRunningUntilFailure name="K">
        <ForceSuccess name="FS">
          <Timeout name="T" msec="150">
            <ScriptedStatus name="A" pattern="R"/>
          </Timeout>
        </ForceSuccess>
      </KeepRunningUntilFailure>
    ticks: 6
    period_ms: 100
    expect:
      - root: RUNNING
        statuses: {K: RUNNING, FS: RUNNING, T: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: RUNNING
        statuses: {K: RUNNING, FS: RUNNING, T: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 2}
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 2, halted_A: 1}
      - root: RUNNING
        statuses: {K: RUNNING, FS: RUNNING, T: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 3, halted_A: 1}
      - root: RUNNING
        statuses: {K: RUNNING, FS: RUNNING, T: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 4, halted_A: 1}
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 4, halted_A: 2}
