node: Tree (tickExactlyOnce / tickRoot)
source: src/bt_factory.cpp (Tree::tickRoot, Tree::initialize)
cases:
  - description: a completed root is reset to IDLE after the tick
    why: Tree::tickRoot calls rootNode()->resetStatus() when the result is SUCCESS or FAILURE.
    xml: |
      <ScriptedStatus name="A" pattern="RS"/>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 2}

  - description: a failing root is reset to IDLE too
    xml: |
      <Sequence name="S">
        <ScriptedStatus name="A" pattern="RF"/>
      </Sequence>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {S: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 2}
