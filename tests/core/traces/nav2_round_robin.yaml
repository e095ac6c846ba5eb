node: RoundRobin (Nav2)
source: ros-navigation/navigation2 nav2_behavior_tree/plugins/control/round_robin_node.cpp
cases:
  - description: each run starts at the child after the last one that succeeded
    why: >
      The index advances after every child that is not RUNNING and survives the reset to IDLE done by
      the parent (only halt() clears it); a SUCCESS ends the run with haltChildren().
    xml: |
      <KeepRunningUntilFailure name="K">
        <RoundRobin name="RR">
          <ScriptedStatus name="A" pattern="F"/>
          <ScriptedStatus name="B" pattern="S"/>
          <ScriptedStatus name="C" pattern="S"/>
        </RoundRobin>
      </KeepRunningUntilFailure>
    ticks: 3
    expect:
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1}
        absent: [ticks_C]
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1, ticks_C: 1}
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 2, ticks_B: 2, ticks_C: 1}

  - description: every child failing gives FAILURE
    xml: |
      <RoundRobin name="RR">
        <ScriptedStatus name="A" pattern="F"/>
        <ScriptedStatus name="B" pattern="F"/>
      </RoundRobin>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 1}

  - description: a running child keeps the index
    xml: |
      <RoundRobin name="RR">
        <ScriptedStatus name="A" pattern="RS"/>
        <ScriptedStatus name="B" pattern="S"/>
      </RoundRobin>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {RR: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 2}
        absent: [ticks_B]

  - description: skipped children are passed over and all skipped gives SKIPPED with the node IDLE
    why: >
      After the loop RoundRobin calls halt() (ControlNode::halt resets its own status to IDLE) and then
      returns SKIPPED, which executeTick does not store. Nav2's test_round_robin_node.cpp test_skikpped
      checks the SKIPPED result; the same halt-then-return code is in every BT.CPP-v4 copy of the node.
      A SKIPPED root has not completed, so the tick loop goes on, as BT.CPP's
      while (!isStatusCompleted(s)) s = tree.tickExactlyOnce(); nothing changes, so each tick is SKIPPED again.
    xml: |
      <RoundRobin name="RR">
        <ScriptedStatus name="A" pattern="S" _skipIf="true"/>
        <ScriptedStatus name="B" pattern="S" _skipIf="true"/>
      </RoundRobin>
    ticks: 3
    expect:
      - root: SKIPPED
        statuses: {}
        absent: [ticks_A, ticks_B]
      - root: SKIPPED
        statuses: {}
        absent: [ticks_A, ticks_B]
      - root: SKIPPED
        statuses: {}
        absent: [ticks_A, ticks_B]
