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

  - description: a literal port that reads as an integer is an int in the subtree
    why: >
      Issue 9 section 3: BT.CPP 4.10 types a literal SubTree port by its text (basic_types.h convertFromString,
      the Any made from the text), so "3" is an int and n + 1 is arithmetic (computed in double, as every
      + of two numbers: 4.0). The 4.x xml_parsing.cpp copies read here (recursivelyCreateSubtree) store the
      text with new_bb->set(name, std::string); the typing is taken from the issue, not re-read in 4.10.
    xml: |
      <root BTCPP_format="4" main_tree_to_execute="Main">
        <BehaviorTree ID="Main">
          <SubTree name="ST" ID="Sub" n="3" out="{m}" copy="{k}"/>
        </BehaviorTree>
        <BehaviorTree ID="Sub">
          <Script name="Calc" code="out := n + 1; copy := n"/>
        </BehaviorTree>
      </root>
    tree_id: Main
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {m: 4.0, k: 3}
        absent: [n, out, copy]

  - description: a literal beyond 32 bits is an int64 and a decimal literal is a double
    why: >
      As the case above (issue 9 section 3): "10000000000" is BT.CPP's int64, "2.5" a double; := stores
      the value with its type, so the copies are exact.
    xml: |
      <root BTCPP_format="4" main_tree_to_execute="Main">
        <BehaviorTree ID="Main">
          <SubTree name="ST" ID="Sub" big="10000000000" x="2.5" o1="{b}" o2="{y}" o3="{z}"/>
        </BehaviorTree>
        <BehaviorTree ID="Sub">
          <Script name="Calc" code="o1 := big; o2 := x; o3 := x * 2"/>
        </BehaviorTree>
      </root>
    tree_id: Main
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {b: 10000000000, y: 2.5, z: 5.0}

  - description: a literal that is not a number stays a string, words that look boolean included
    why: Issue 9 section 3, "anything else a string"; 'a' + 'b' concatenates two strings.
    xml: |
      <root BTCPP_format="4" main_tree_to_execute="Main">
        <BehaviorTree ID="Main">
          <SubTree name="ST" ID="Sub" w="kitchen" t="true" v="3 apples" o1="{r}" o2="{s}" o3="{u}"/>
        </BehaviorTree>
        <BehaviorTree ID="Sub">
          <Script name="Calc" code="o1 := w + '!'; o2 := t; o3 := v"/>
        </BehaviorTree>
      </root>
    tree_id: Main
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {r: kitchen!, s: "true", u: 3 apples}
