node: Repeat
source: src/decorators/repeat_node.cpp
cases:
  - description: one cycle per tick when the child succeeds synchronously
    why: >
      After a SUCCESS of a child that was IDLE before the tick, tick() returns RUNNING
      (requiresWakeUp() && prev_status == IDLE && do_loop). The last cycle returns SUCCESS.
    xml: |
      <Repeat name="Rp" num_cycles="3">
        <ScriptedStatus name="A" pattern="S"/>
      </Repeat>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {Rp: RUNNING}
        blackboard: {ticks_A: 1}
      - root: RUNNING
        statuses: {Rp: RUNNING}
        blackboard: {ticks_A: 2}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 3}

  - description: a failure ends the Repeat with FAILURE
    xml: |
      <Repeat name="Rp" num_cycles="5">
        <ScriptedStatus name="A" pattern="SF"/>
      </Repeat>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {Rp: RUNNING}
        blackboard: {ticks_A: 1}
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 2}

  - description: a child that was RUNNING and succeeds starts its next cycle within the same tick
    why: >
      From tick 2 on A was RUNNING before the tick, so after its SUCCESS there is no early return and
      the loop ticks it again at once (it answers R): two child ticks per tree tick.
    xml: |
      <Repeat name="Rp" num_cycles="3">
        <ScriptedStatus name="A" pattern="RS"/>
      </Repeat>
    ticks: 6
    expect:
      - root: RUNNING
        statuses: {Rp: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: RUNNING
        statuses: {Rp: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 3}
      - root: RUNNING
        statuses: {Rp: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 5}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 6}

  - description: num_cycles -1 repeats forever
    xml: |
      <Repeat name="Rp" num_cycles="-1">
        <ScriptedStatus name="A" pattern="S"/>
      </Repeat>
    ticks: 4
    expect:
      - root: RUNNING
        blackboard: {ticks_A: 1}
      - root: RUNNING
        blackboard: {ticks_A: 2}
      - root: RUNNING
        blackboard: {ticks_A: 3}
      - root: RUNNING
        statuses: {Rp: RUNNING}
        blackboard: {ticks_A: 4}

  - description: a skipped child makes the Repeat SKIPPED
    why: >
      A SKIPPED root has not completed, so the tick loop goes on, as BT.CPP's
      while (!isStatusCompleted(s)) s = tree.tickExactlyOnce(); nothing changes, so each tick is SKIPPED again.
    xml: |
      <Repeat name="Rp" num_cycles="3">
        <ScriptedStatus name="A" pattern="S" _skipIf="true"/>
      </Repeat>
    ticks: 3
    expect:
      - root: SKIPPED
        statuses: {Rp: RUNNING}
        absent: [ticks_A]
      - root: SKIPPED
        statuses: {Rp: RUNNING}
        absent: [ticks_A]
      - root: SKIPPED
        statuses: {Rp: RUNNING}
        absent: [ticks_A]
