node: WhileDoElse
source: src/controls/while_do_else_node.cpp
cases:
  - description: the condition is re-ticked each tick and its change halts the running branch
    why: >
      On SUCCESS haltChild(2) then tick child 1; on FAILURE haltChild(1) then tick child 2. The
      condition keeps its status while a branch runs (only resetChildren() at completion clears it).
    xml: |
      <WhileDoElse name="W">
        <ScriptedStatus name="C" pattern="SSF"/>
        <ScriptedStatus name="D" pattern="R"/>
        <ScriptedStatus name="E" pattern="S"/>
      </WhileDoElse>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {W: RUNNING, C: SUCCESS, D: RUNNING}
        blackboard: {ticks_C: 1, ticks_D: 1}
      - root: RUNNING
        statuses: {W: RUNNING, C: SUCCESS, D: RUNNING}
        blackboard: {ticks_C: 2, ticks_D: 2}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_C: 3, ticks_D: 2, halted_D: 1, ticks_E: 1}

  - description: switching from the else branch to the then branch halts the else branch
    xml: |
      <WhileDoElse name="W">
        <ScriptedStatus name="C" pattern="FS"/>
        <ScriptedStatus name="D" pattern="S"/>
        <ScriptedStatus name="E" pattern="R"/>
      </WhileDoElse>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {W: RUNNING, C: FAILURE, E: RUNNING}
        blackboard: {ticks_C: 1, ticks_E: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_C: 2, ticks_D: 1, ticks_E: 1, halted_E: 1}

  - description: a running condition returns RUNNING and leaves the running branch alone
    why: The condition RUNNING path returns before any haltChild(), so D stays RUNNING and is not ticked.
    xml: |
      <WhileDoElse name="W">
        <ScriptedStatus name="C" pattern="SR"/>
        <ScriptedStatus name="D" pattern="R"/>
        <ScriptedStatus name="E" pattern="S"/>
      </WhileDoElse>
    ticks: 2
    expect:
      - root: RUNNING
        statuses: {W: RUNNING, C: SUCCESS, D: RUNNING}
        blackboard: {ticks_C: 1, ticks_D: 1}
      - root: RUNNING
        statuses: {W: RUNNING, C: RUNNING, D: RUNNING}
        blackboard: {ticks_C: 2, ticks_D: 1}
        absent: [halted_D]

  - description: with two children a false condition gives FAILURE and resets the children
    xml: |
      <WhileDoElse name="W">
        <ScriptedStatus name="C" pattern="F"/>
        <ScriptedStatus name="D" pattern="S"/>
      </WhileDoElse>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_C: 1}
        absent: [ticks_D]
