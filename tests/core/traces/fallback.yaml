node: Fallback
source: src/controls/fallback_node.cpp
cases:
  - description: the first success ends the Fallback and later children are not ticked
    xml: |
      <Fallback name="FB">
        <ScriptedStatus name="A" pattern="F"/>
        <ScriptedStatus name="B" pattern="S"/>
        <ScriptedStatus name="C" pattern="S"/>
      </Fallback>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 1}
        absent: [ticks_C]

  - description: all children failing within one tick gives FAILURE
    xml: |
      <Fallback name="FB">
        <ScriptedStatus name="A" pattern="F"/>
        <ScriptedStatus name="B" pattern="F"/>
      </Fallback>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 1}

  - description: a running child keeps the index and failed children keep FAILURE meanwhile
    xml: |
      <Fallback name="FB">
        <ScriptedStatus name="A" pattern="F"/>
        <ScriptedStatus name="B" pattern="RF"/>
        <ScriptedStatus name="C" pattern="S"/>
      </Fallback>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {FB: RUNNING, A: FAILURE, B: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1}
        absent: [ticks_C]
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 2, ticks_C: 1}

  - description: a skipped child is passed over
    xml: |
      <Fallback name="FB">
        <ScriptedStatus name="A" pattern="S" _skipIf="true"/>
        <ScriptedStatus name="B" pattern="F"/>
      </Fallback>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_B: 1}
        absent: [ticks_A]

  - description: all children skipped makes it SKIPPED and leaves it RUNNING
    why: >
      A SKIPPED root has not completed, so the tick loop goes on, as BT.CPP's
      while (!isStatusCompleted(s)) s = tree.tickExactlyOnce(); nothing changes, so each tick is SKIPPED again.
    xml: |
      <Fallback name="FB">
        <ScriptedStatus name="A" pattern="S" _skipIf="true"/>
        <ScriptedStatus name="B" pattern="S" _skipIf="true"/>
      </Fallback>
    ticks: 3
    expect:
      - root: SKIPPED
        statuses: {FB: RUNNING}
        absent: [ticks_A, ticks_B]
      - root: SKIPPED
        statuses: {FB: RUNNING}
        absent: [ticks_A, ticks_B]
      - root: SKIPPED
        statuses: {FB: RUNNING}
        absent: [ticks_A, ticks_B]

  - description: a halted Fallback starts again from its first child
    why: FallbackNode::halt() sets current_child_idx_=0; the halt in tick 2 counts for the RUNNING B.
    xml: |
      <ReactiveSequence name="RS">
        <ScriptedStatus name="C" pattern="SRS"/>
        <Fallback name="FB">
          <ScriptedStatus name="A" pattern="F"/>
          <ScriptedStatus name="B" pattern="RS"/>
        </Fallback>
      </ReactiveSequence>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {RS: RUNNING, FB: RUNNING, A: FAILURE, B: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1}
      - root: RUNNING
        statuses: {RS: RUNNING, C: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1, halted_B: 1}
      - root: RUNNING
        statuses: {RS: RUNNING, FB: RUNNING, A: FAILURE, B: RUNNING}
        blackboard: {ticks_A: 2, ticks_B: 2, halted_B: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 2, ticks_B: 3, ticks_C: 4, halted_B: 1}
