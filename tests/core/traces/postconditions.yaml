node: postconditions _onSuccess, _onFailure, _post, _onHalted
source: src/tree_node.cpp (TreeNode::checkPostConditions, TreeNode::haltNode)
cases:
  - description: _onSuccess or _onFailure and then _post run when the node completes
    xml: |
      <Sequence name="S">
        <ScriptedStatus name="A" pattern="S" _onSuccess="s := 1" _onFailure="sf := 1" _post="p := 'a'"/>
        <ScriptedStatus name="B" pattern="F" _onSuccess="fs := 2" _onFailure="f := 2" _post="q := 3"/>
      </Sequence>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {s: 1, p: a, f: 2, q: 3}
        absent: [sf, fs]

  - description: postconditions do not run while the node is RUNNING
    xml: |
      <ScriptedStatus name="A" pattern="RS" _post="p := ticks_A"/>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {A: RUNNING}
        blackboard: {ticks_A: 1}
        absent: [p]
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 2, p: 2}

  - description: postconditions run when a precondition decides the result, but not when skipped
    why: executeTick calls checkPostConditions for any completed status, including one from _successIf.
    xml: |
      <Sequence name="S">
        <ScriptedStatus name="A" pattern="F" _successIf="true" _onSuccess="x := 1"/>
        <ScriptedStatus name="B" pattern="S" _skipIf="true" _post="y := 1"/>
      </Sequence>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {x: 1}
        absent: [ticks_A, ticks_B, y]

  - description: _onHalted runs when a running node is halted by its parent
    xml: |
      <ReactiveSequence name="RS">
        <ScriptedStatus name="C" pattern="SF"/>
        <ScriptedStatus name="A" pattern="R" _onHalted="h := 5" _post="p := 1"/>
      </ReactiveSequence>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {RS: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
        absent: [h]
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 1, halted_A: 1, h: 5}
        absent: [p]

  - description: _onHalted runs when _while halts the node
    why: BT.CPP test Preconditions.WhileCallsOnHalt; haltNode() runs the ON_HALTED script after halt().
    xml: |
      <ReactiveSequence name="RS">
        <ScriptedStatus name="C" pattern="S"/>
        <ScriptedStatus name="A" pattern="R" _while="ticks_C &lt; 3" _onHalted="h := 69"/>
      </ReactiveSequence>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {RS: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1, ticks_C: 1}
        absent: [h]
      - root: RUNNING
        statuses: {RS: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 2, ticks_C: 2}
        absent: [h]
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 2, ticks_C: 3, halted_A: 1, h: 69}
