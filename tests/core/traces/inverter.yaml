node: Inverter
source: src/decorators/inverter_node.cpp
cases:
  - description: SUCCESS becomes FAILURE
    xml: |
      <Inverter name="I">
        <ScriptedStatus name="A" pattern="S"/>
      </Inverter>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 1}

  - description: FAILURE becomes SUCCESS
    xml: |
      <Inverter name="I">
        <ScriptedStatus name="A" pattern="F"/>
      </Inverter>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1}

  - description: RUNNING passes through and the completed child is reset
    why: DecoratorNode::executeTick (and resetChild in tick) set a completed child back to IDLE.
    xml: |
      <Inverter name="I">
        <ScriptedStatus name="A" pattern="RS"/>
      </Inverter>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {I: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 2}

  - description: a skipped child makes the Inverter SKIPPED and leaves it RUNNING
    why: >
      tick() sets RUNNING before ticking the child, then returns SKIPPED, which is never stored.
      A SKIPPED root has not completed, so the tick loop goes on, as BT.CPP's
      while (!isStatusCompleted(s)) s = tree.tickExactlyOnce(); nothing changes, so each tick is SKIPPED again.
    xml: |
      <Inverter name="I">
        <ScriptedStatus name="A" pattern="S" _skipIf="true"/>
      </Inverter>
    ticks: 3
    expect:
      - root: SKIPPED
        statuses: {I: RUNNING}
        absent: [ticks_A]
      - root: SKIPPED
        statuses: {I: RUNNING}
        absent: [ticks_A]
      - root: SKIPPED
        statuses: {I: RUNNING}
        absent: [ticks_A]
