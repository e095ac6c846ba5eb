node: SubTree
source: src/decorators/subtree_node.cpp, src/xml_parsing.cpp (recursivelyCreateSubtree), src/blackboard.cpp
cases:
  - description: explicit remapping reads and writes the parent's entries
    why: >
      inp/outp are remapped (addSubtreeRemapping). Writing outp creates the entry b in the parent
      (createEntryImpl follows internal_to_external_). inp + 1 is computed in double.
    xml: |
      <root BTCPP_format="4" main_tree_to_execute="Main">
        <BehaviorTree ID="Main">
          <Sequence name="S">
            <Script name="Init" code="a := 3"/>
            <SubTree name="ST" ID="Sub" inp="{a}" outp="{b}"/>
          </Sequence>
        </BehaviorTree>
        <BehaviorTree ID="Sub">
          <Script name="Calc" code="outp := inp + 1"/>
        </BehaviorTree>
      </root>
    tree_id: Main
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {a: 3, b: 4.0}
        absent: [inp, outp]

  - description: "{=} remaps a port to the parent entry of the same name"
    why: xml_parsing turns an attribute value "{=}" into "{<attribute name>}".
    xml: |
      <root BTCPP_format="4" main_tree_to_execute="Main">
        <BehaviorTree ID="Main">
          <SubTree name="ST" ID="Sub" x="{=}"/>
        </BehaviorTree>
        <BehaviorTree ID="Sub">
          <Script name="Write" code="x := 7"/>
        </BehaviorTree>
      </root>
    tree_id: Main
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {x: 7}

  - description: without remapping the subtree's entries stay in its own blackboard
    xml: |
      <root BTCPP_format="4" main_tree_to_execute="Main">
        <BehaviorTree ID="Main">
          <SubTree name="ST" ID="Sub"/>
        </BehaviorTree>
        <BehaviorTree ID="Sub">
          <Sequence name="SubSeq">
            <Script name="Write" code="y := 1"/>
            <ScriptCondition name="Check" code="y == 1"/>
          </Sequence>
        </BehaviorTree>
      </root>
    tree_id: Main
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        absent: [y]

  - description: _autoremap shares every entry with the parent except those starting with _
    why: >
      With autoremapping, getEntry and createEntryImpl go to the parent for every key that is not
      private (IsPrivateKey: the key starts with '_'); _p stays local.
    xml: |
      <root BTCPP_format="4" main_tree_to_execute="Main">
        <BehaviorTree ID="Main">
          <Sequence name="S">
            <Script name="Init" code="a := 5"/>
            <SubTree name="ST" ID="Sub" _autoremap="true"/>
          </Sequence>
        </BehaviorTree>
        <BehaviorTree ID="Sub">
          <Script name="Write" code="z := 2; _p := 3; c := a * 2"/>
        </BehaviorTree>
      </root>
    tree_id: Main
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {a: 5, z: 2, c: 10.0}
        absent: [_p]

  - description: a literal port value is a string set in the subtree's blackboard
    xml: |
      <root BTCPP_format="4" main_tree_to_execute="Main">
        <BehaviorTree ID="Main">
          <SubTree name="ST" ID="Sub" lit="hello" out="{r}"/>
        </BehaviorTree>
        <BehaviorTree ID="Sub">
          <Script name="Copy" code="out := lit"/>
        </BehaviorTree>
      </root>
    tree_id: Main
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {r: hello}
        absent: [lit, out]

  - description: a running subtree reports RUNNING and its child counts in the root blackboard
    xml: |
      <root BTCPP_format="4" main_tree_to_execute="Main">
        <BehaviorTree ID="Main">
          <SubTree name="ST" ID="Sub"/>
        </BehaviorTree>
        <BehaviorTree ID="Sub">
          <ScriptedStatus name="SA" pattern="RS"/>
        </BehaviorTree>
      </root>
    tree_id: Main
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {ST: RUNNING, SA: RUNNING}
        blackboard: {ticks_SA: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_SA: 2}

  - description: a SubTree with _skipIf is not entered
    why: BT.CPP test SkippingLogic.SkipSubtree.
    xml: |
      <root BTCPP_format="4" main_tree_to_execute="Main">
        <BehaviorTree ID="Main">
          <Sequence name="S">
            <ScriptedStatus name="A" pattern="S"/>
            <Script name="Flag" code="data := true"/>
            <SubTree name="ST" ID="Sub" _skipIf="data"/>
          </Sequence>
        </BehaviorTree>
        <BehaviorTree ID="Sub">
          <ScriptedStatus name="SB" pattern="S"/>
        </BehaviorTree>
      </root>
    tree_id: Main
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1}
        absent: [ticks_SB]
