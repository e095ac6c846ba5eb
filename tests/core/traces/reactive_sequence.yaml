node: ReactiveSequence
source: src/controls/reactive_sequence.cpp
cases:
  - description: earlier children are re-ticked every tick and reset while a later child runs
    why: >
      Every tick restarts at child 0. When a child returns RUNNING, haltChild(i) is called on every
      other child, which resets the completed condition C to IDLE.
    xml: |
      <ReactiveSequence name="RS">
        <ScriptedStatus name="C" pattern="S"/>
        <ScriptedStatus name="A" pattern="RRS"/>
      </ReactiveSequence>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {RS: RUNNING, A: RUNNING}
        blackboard: {ticks_C: 1, ticks_A: 1}
      - root: RUNNING
        statuses: {RS: RUNNING, A: RUNNING}
        blackboard: {ticks_C: 2, ticks_A: 2}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_C: 3, ticks_A: 3}

  - description: a condition that fails halts the running child
    why: On FAILURE resetChildren() halts every RUNNING child (haltNode) and resets all to IDLE.
    xml: |
      <ReactiveSequence name="RS">
        <ScriptedStatus name="C" pattern="SSF"/>
        <ScriptedStatus name="A" pattern="R"/>
      </ReactiveSequence>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {RS: RUNNING, A: RUNNING}
        blackboard: {ticks_C: 1, ticks_A: 1}
        absent: [halted_A]
      - root: RUNNING
        statuses: {RS: RUNNING, A: RUNNING}
        blackboard: {ticks_C: 2, ticks_A: 2}
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_C: 3, ticks_A: 2, halted_A: 1}

  - description: an earlier child turning RUNNING halts the later running child
    xml: |
      <ReactiveSequence name="RS">
        <ScriptedStatus name="C" pattern="SR"/>
        <ScriptedStatus name="A" pattern="R"/>
      </ReactiveSequence>
    ticks: 2
    expect:
      - root: RUNNING
        statuses: {RS: RUNNING, A: RUNNING}
        blackboard: {ticks_C: 1, ticks_A: 1}
      - root: RUNNING
        statuses: {RS: RUNNING, C: RUNNING}
        blackboard: {ticks_C: 2, ticks_A: 1, halted_A: 1}

  - description: a halted child starts over when it is ticked again
    why: >
      haltNode() rewinds A; in tick 3 it starts its pattern from the first letter again, so it needs
      three more ticks to succeed.
    xml: |
      <ReactiveSequence name="RS">
        <ScriptedStatus name="C" pattern="SRSSS"/>
        <ScriptedStatus name="A" pattern="RRS"/>
      </ReactiveSequence>
    ticks: 8
    expect:
      - root: RUNNING
        statuses: {RS: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: RUNNING
        statuses: {RS: RUNNING, C: RUNNING}
        blackboard: {ticks_A: 1, halted_A: 1}
      - root: RUNNING
        statuses: {RS: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 2, halted_A: 1}
      - root: RUNNING
        statuses: {RS: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 3, halted_A: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 4, ticks_C: 5, halted_A: 1}

  - description: a skipped child is passed over
    why: The SKIPPED case calls haltChild(index) "to allow it to be skipped again" and goes on.
    xml: |
      <ReactiveSequence name="RS">
        <ScriptedStatus name="C" pattern="S" _skipIf="true"/>
        <ScriptedStatus name="A" pattern="RS"/>
      </ReactiveSequence>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {RS: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
        absent: [ticks_C]
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 2}
        absent: [ticks_C]

  - description: all children skipped makes it SKIPPED and leaves it RUNNING
    why: >
      A SKIPPED root has not completed, so the tick loop goes on, as BT.CPP's
      while (!isStatusCompleted(s)) s = tree.tickExactlyOnce(); nothing changes, so each tick is SKIPPED again.
    xml: |
      <ReactiveSequence name="RS">
        <ScriptedStatus name="C" pattern="S" _skipIf="true"/>
        <ScriptedStatus name="A" pattern="S" _skipIf="true"/>
      </ReactiveSequence>
    ticks: 3
    expect:
      - root: SKIPPED
        statuses: {RS: RUNNING}
        absent: [ticks_A, ticks_C]
      - root: SKIPPED
        statuses: {RS: RUNNING}
        absent: [ticks_A, ticks_C]
      - root: SKIPPED
        statuses: {RS: RUNNING}
        absent: [ticks_A, ticks_C]
