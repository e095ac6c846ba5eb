node: IfThenElse
source: src/controls/if_then_else_node.cpp
cases:
  - description: a true condition runs the then branch and is not re-ticked while it runs
    why: IfThenElse is not reactive; child_idx_ stays 1 while the branch is RUNNING, and C keeps SUCCESS.
    xml: |
      <IfThenElse name="ITE">
        <ScriptedStatus name="C" pattern="S"/>
        <ScriptedStatus name="T" pattern="RS"/>
        <ScriptedStatus name="E" pattern="S"/>
      </IfThenElse>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {ITE: RUNNING, C: SUCCESS, T: RUNNING}
        blackboard: {ticks_C: 1, ticks_T: 1}
        absent: [ticks_E]
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_C: 1, ticks_T: 2}
        absent: [ticks_E]

  - description: a false condition runs the else branch, whose result is returned
    xml: |
      <IfThenElse name="ITE">
        <ScriptedStatus name="C" pattern="F"/>
        <ScriptedStatus name="T" pattern="S"/>
        <ScriptedStatus name="E" pattern="F"/>
      </IfThenElse>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_C: 1, ticks_E: 1}
        absent: [ticks_T]

  - description: with two children a false condition returns FAILURE without resetting the condition
    why: The two-children FAILURE path returns before resetChildren(), so C still reports FAILURE.
    xml: |
      <IfThenElse name="ITE">
        <ScriptedStatus name="C" pattern="F"/>
        <ScriptedStatus name="T" pattern="S"/>
      </IfThenElse>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {C: FAILURE}
        blackboard: {ticks_C: 1}
        absent: [ticks_T]

  - description: a running condition is ticked again before a branch is chosen
    xml: |
      <IfThenElse name="ITE">
        <ScriptedStatus name="C" pattern="RS"/>
        <ScriptedStatus name="T" pattern="S"/>
        <ScriptedStatus name="E" pattern="S"/>
      </IfThenElse>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {ITE: RUNNING, C: RUNNING}
        blackboard: {ticks_C: 1}
        absent: [ticks_T, ticks_E]
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_C: 2, ticks_T: 1}
        absent: [ticks_E]
