node: Precondition
source: include/behaviortree_cpp/decorators/script_precondition.h (PreconditionNode)
cases:
  - description: a true script ticks the child, whose result is returned
    xml: |
      <Precondition name="P" if="true" else="FAILURE">
        <ScriptedStatus name="A" pattern="RS"/>
      </Precondition>
    ticks: 3
    expect:
      - root: RUNNING
        statuses: {P: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 2}

  - description: a false script returns the else status without ticking the child
    xml: |
      <Sequence name="S">
        <Precondition name="P" if="false" else="SUCCESS">
          <ScriptedStatus name="A" pattern="F"/>
        </Precondition>
        <Precondition name="Q" if="1 > 2" else="FAILURE">
          <ScriptedStatus name="B" pattern="S"/>
        </Precondition>
      </Sequence>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        absent: [ticks_A, ticks_B]

  - description: the script is not checked again while the child runs
    why: >
      tick() evaluates the script only when _children_running is false (tick_children =
      _children_running || (_children_running = script)); the flag is cleared when the child completes.
      In tick 2, go is false but the running child is ticked to completion.
    xml: |
      <Sequence name="S">
        <Script name="Init" code="go := true"/>
        <Precondition name="P" if="go" else="FAILURE">
          <Sequence name="Q">
            <Script name="Stop" code="go := false"/>
            <ScriptedStatus name="A" pattern="RS"/>
          </Sequence>
        </Precondition>
      </Sequence>
    ticks: 3
    expect:
      - root: RUNNING
        statuses: {S: RUNNING, Init: SUCCESS, P: RUNNING, Q: RUNNING, Stop: SUCCESS, A: RUNNING}
        blackboard: {go: false, ticks_A: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {go: false, ticks_A: 2}

  - description: a Precondition halted while its child ran ticks the child again without checking the script
    why: >
      PreconditionNode does not override halt(), so DecoratorNode::halt() halts the child but leaves
      _children_running true. Tick 2: G fails, the ReactiveSequence halts P (halted_A 1) and Off sets
      enter false; the run goes on because KeepRunningUntilFailure restarts its child. Tick 3: P is IDLE again, yet it skips the "if" check and ticks A (enter is false).
    xml: |
      <KeepRunningUntilFailure name="K">
      <Sequence name="Root">
        <RunOnce name="R1"><Script name="Init" code="enter := true"/></RunOnce>
        <Fallback name="FB">
          <ReactiveSequence name="RS">
            <ScriptedStatus name="G" pattern="SF"/>
            <Precondition name="P" if="enter" else="FAILURE">
              <ScriptedStatus name="A" pattern="RS"/>
            </Precondition>
          </ReactiveSequence>
          <Script name="Off" code="enter := false"/>
        </Fallback>
      </Sequence>
      </KeepRunningUntilFailure>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {K: RUNNING, Root: RUNNING, R1: SUCCESS, FB: RUNNING, RS: RUNNING, P: RUNNING, A: RUNNING}
        blackboard: {enter: true, ticks_G: 1, ticks_A: 1}
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {enter: false, ticks_G: 2, ticks_A: 1, halted_A: 1}
      - root: RUNNING
        statuses: {K: RUNNING, Root: RUNNING, FB: RUNNING, RS: RUNNING, P: RUNNING, A: RUNNING}
        blackboard: {enter: false, ticks_G: 3, ticks_A: 2, halted_A: 1}
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {enter: false, ticks_G: 4, ticks_A: 2, halted_A: 2}
