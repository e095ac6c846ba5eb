node: AlwaysSuccess, AlwaysFailure, Script, ScriptCondition, SetBlackboard
source: >
  include/behaviortree_cpp/actions/always_success_node.h, always_failure_node.h, script_node.h,
  script_condition.h, set_blackboard_node.h; scripting in include/behaviortree_cpp/scripting/operators.hpp
cases:
  - description: AlwaysSuccess and AlwaysFailure
    xml: |
      <Fallback name="FB">
        <AlwaysFailure name="AF"/>
        <Sequence name="S">
          <AlwaysSuccess name="AS"/>
          <ScriptedStatus name="A" pattern="S"/>
        </Sequence>
      </Fallback>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1}

  - description: Script results keep BT.CPP's types
    why: >
      Integer literals are int64 and real literals double (Integer/Real tokens); every arithmetic
      operator on two numbers computes in double (ExprBinaryArithmetic casts both to double), and a
      comparison yields Any(1.0) or Any(0.0). A fresh entry takes the value as it is.
    xml: |
      <Script name="Sc" code="a := 1; b := 2.5; c := 'txt'; d := 1 + 2; e := 3 > 2; f := a; g := 'ab' + 'cd'"/>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {a: 1, b: 2.5, c: txt, d: 3.0, e: 1.0, f: 1, g: abcd}

  - description: compound assignment to an int entry keeps the entry an int
    why: >
      ExprAssignment computes x += 2 in double and then temp_variable.copyInto(*dst_ptr) converts the
      double back to the entry's int64 type (3.0 converts without loss).
    xml: |
      <Sequence name="S">
        <Script name="Init" code="x := 1"/>
        <Script name="Add" code="x += 2"/>
      </Sequence>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {x: 3}

  - description: ScriptCondition returns SUCCESS when the expression is true and FAILURE otherwise
    xml: |
      <Sequence name="S">
        <ScriptedStatus name="A" pattern="S"/>
        <Fallback name="FB">
          <ScriptCondition name="No" code="ticks_A == 2"/>
          <ScriptCondition name="Yes" code="ticks_A == 1"/>
        </Fallback>
      </Sequence>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1}

  - description: a false ScriptCondition fails the Sequence and a Script copies an int entry as int
    xml: |
      <Sequence name="S">
        <ScriptedStatus name="A" pattern="S"/>
        <Script name="Mark" code="seen := ticks_A"/>
        <ScriptCondition name="Check" code="ticks_A > 1"/>
        <Script name="After" code="after := 1"/>
      </Sequence>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 1, seen: 1}
        absent: [after]

  - description: SetBlackboard writes the literal value as a string
    why: out_value = BT::Any(value_str); the new entry keeps the string.
    xml: |
      <SetBlackboard name="SB" value="42" output_key="k"/>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {k: "42"}

  - description: SetBlackboard with a blackboard pointer copies the value and its type
    xml: |
      <Sequence name="S">
        <Script name="Init" code="src := 5"/>
        <SetBlackboard name="SB" value="{src}" output_key="dst"/>
      </Sequence>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {src: 5, dst: 5}

  - description: SetBlackboard over an entry a Script made converts instead of emptying it
    deliberate_difference: true
    why: >
      BT.CPP empties the entry: the entry's TypeInfo is AnyTypeAllowed (not std::string), so the
      string goes through dst_entry->info.parseString(), which has no converter and returns an empty
      Any that is then stored. dream-bt converts the string to the entry's current type instead (the
      result BT.CPP gives when the entry came from a typed port). See docs/btcpp-semantics.md.
    xml: |
      <Sequence name="S">
        <Script name="Init" code="x := 5"/>
        <SetBlackboard name="SB" value="7" output_key="x"/>
      </Sequence>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {x: 7}
