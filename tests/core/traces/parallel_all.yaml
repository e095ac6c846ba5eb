node: ParallelAll
source: src/controls/parallel_all_node.cpp
cases:
  - description: waits for every child and fails when failures reach max_failures
    xml: |
      <ParallelAll name="PA" max_failures="1">
        <ScriptedStatus name="A" pattern="F"/>
        <ScriptedStatus name="B" pattern="RS"/>
      </ParallelAll>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {PA: RUNNING, A: FAILURE, B: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1}
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 2}

  - description: fewer failures than max_failures gives SUCCESS once all are done
    xml: |
      <ParallelAll name="PA" max_failures="2">
        <ScriptedStatus name="A" pattern="F"/>
        <ScriptedStatus name="B" pattern="RS"/>
      </ParallelAll>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {PA: RUNNING, A: FAILURE, B: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 2}
