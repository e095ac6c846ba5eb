node: preconditions _failureIf, _successIf, _skipIf, _while
source: src/tree_node.cpp (TreeNode::executeTick, TreeNode::checkPreConditions)
cases:
  - description: _failureIf true fails the node without ticking it
    xml: |
      <Sequence name="S">
        <ScriptedStatus name="A" pattern="S" _failureIf="true"/>
        <ScriptedStatus name="B" pattern="S"/>
      </Sequence>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        absent: [ticks_A, ticks_B]

  - description: _successIf true succeeds the node without ticking it and its status is stored
    why: executeTick stores a SUCCESS/FAILURE decided by a precondition (only SKIPPED is not stored).
    xml: |
      <Sequence name="S">
        <ScriptedStatus name="A" pattern="F" _successIf="true"/>
        <ScriptedStatus name="B" pattern="RS"/>
      </Sequence>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {S: RUNNING, A: SUCCESS, B: RUNNING}
        blackboard: {ticks_B: 1}
        absent: [ticks_A]
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_B: 2}
        absent: [ticks_A]

  - description: _failureIf is checked before _successIf and _skipIf
    why: PreCond order is FAILURE_IF, SUCCESS_IF, SKIP_IF, WHILE_TRUE; the first that decides wins.
    xml: |
      <Fallback name="FB">
        <ScriptedStatus name="A" pattern="S" _skipIf="true" _successIf="true" _failureIf="true"/>
        <ScriptedStatus name="B" pattern="S" _skipIf="true" _successIf="true"/>
      </Fallback>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        absent: [ticks_A, ticks_B]

  - description: _skipIf skips a whole composite
    xml: |
      <Fallback name="FB">
        <Sequence name="S" _skipIf="true">
          <ScriptedStatus name="A" pattern="S"/>
        </Sequence>
        <ScriptedStatus name="B" pattern="F"/>
      </Fallback>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_B: 1}
        absent: [ticks_A]

  - description: preconditions are evaluated again each time the node starts from IDLE
    why: >
      BT.CPP test Preconditions.Issue533 with ScriptedStatus leaves: each run a different child is not
      skipped, and its _onSuccess selects the next one.
    xml: |
      <Sequence name="Root">
        <Script name="Init" code="x := 3"/>
        <KeepRunningUntilFailure name="K">
          <Sequence name="S">
            <ScriptedStatus name="A" pattern="S" _skipIf="x != 1"/>
            <ScriptedStatus name="B" pattern="S" _skipIf="x != 2" _onSuccess="x = 1"/>
            <ScriptedStatus name="C" pattern="S" _skipIf="x != 3" _onSuccess="x = 2"/>
          </Sequence>
        </KeepRunningUntilFailure>
      </Sequence>
    ticks: 3
    expect:
      - root: RUNNING
        statuses: {Root: RUNNING, Init: SUCCESS, K: RUNNING}
        blackboard: {x: 2, ticks_C: 1}
        absent: [ticks_A, ticks_B]
      - root: RUNNING
        statuses: {Root: RUNNING, Init: SUCCESS, K: RUNNING}
        blackboard: {x: 1, ticks_B: 1, ticks_C: 1}
        absent: [ticks_A]
      - root: RUNNING
        statuses: {Root: RUNNING, Init: SUCCESS, K: RUNNING}
        blackboard: {x: 1, ticks_A: 1, ticks_B: 1, ticks_C: 1}

  - description: _successIf and _skipIf are ignored while the node is RUNNING
    why: >
      checkPreConditions applies them only when the node is IDLE (BT.CPP tests Issue615). From tick 2
      the conditions are true but A is RUNNING, so it keeps being ticked.
    xml: |
      <ReactiveSequence name="RS">
        <ScriptedStatus name="C" pattern="S"/>
        <ScriptedStatus name="A" pattern="RRS" _successIf="ticks_C &gt;= 2" _skipIf="ticks_C &gt;= 2"/>
      </ReactiveSequence>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {RS: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1, ticks_C: 1}
      - root: RUNNING
        statuses: {RS: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 2, ticks_C: 2}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 3, ticks_C: 3}

  - description: _while false on an IDLE node skips it
    xml: |
      <Sequence name="S">
        <ScriptedStatus name="A" pattern="F" _while="false"/>
        <ScriptedStatus name="B" pattern="S"/>
      </Sequence>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_B: 1}
        absent: [ticks_A]

  - description: _while turning false halts the running node, which is then SKIPPED
    why: >
      For a RUNNING node with a false _while, checkPreConditions calls haltNode() and returns SKIPPED;
      the ReactiveSequence then finishes with SUCCESS because C succeeded.
    xml: |
      <ReactiveSequence name="RS">
        <ScriptedStatus name="C" pattern="S"/>
        <ScriptedStatus name="A" pattern="R" _while="ticks_C &lt; 3"/>
      </ReactiveSequence>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {RS: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1, ticks_C: 1}
      - root: RUNNING
        statuses: {RS: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 2, ticks_C: 2}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 2, ticks_C: 3, halted_A: 1}

  - description: a leaf root skipped by a precondition stays IDLE
    why: >
      tick() is never called, and executeTick does not store SKIPPED.
      A SKIPPED root has not completed, so the tick loop goes on, as BT.CPP's
      while (!isStatusCompleted(s)) s = tree.tickExactlyOnce(); nothing changes, so each tick is SKIPPED again.
    xml: |
      <ScriptedStatus name="A" pattern="S" _skipIf="true"/>
    ticks: 3
    expect:
      - root: SKIPPED
        statuses: {}
        absent: [ticks_A]
      - root: SKIPPED
        statuses: {}
        absent: [ticks_A]
      - root: SKIPPED
        statuses: {}
        absent: [ticks_A]
