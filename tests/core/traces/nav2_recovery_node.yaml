node: RecoveryNode (Nav2)
source: ros-navigation/navigation2 nav2_behavior_tree/plugins/control/recovery_node.cpp
cases:
  - description: a failure runs the recovery and retries the first child within the same tick
    why: >
      The while loop (current_child_idx_ < 2 && retry_count_ <= number_of_retries_) goes on after the
      recovery succeeds (retry_count_=1, index back to 0) and ticks A again, all in one tick.
    xml: |
      <RecoveryNode name="RN" number_of_retries="1">
        <ScriptedStatus name="A" pattern="FS"/>
        <ScriptedStatus name="R" pattern="S"/>
      </RecoveryNode>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 2, ticks_R: 1}

  - description: failing again after the last retry gives FAILURE
    xml: |
      <RecoveryNode name="RN" number_of_retries="1">
        <ScriptedStatus name="A" pattern="F"/>
        <ScriptedStatus name="R" pattern="S"/>
      </RecoveryNode>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 2, ticks_R: 1}

  - description: a running recovery keeps the node RUNNING with the first child reset
    why: haltChild(0) resets the failed first child before the recovery is ticked.
    xml: |
      <RecoveryNode name="RN" number_of_retries="1">
        <ScriptedStatus name="A" pattern="F"/>
        <ScriptedStatus name="R" pattern="RS"/>
      </RecoveryNode>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {RN: RUNNING, R: RUNNING}
        blackboard: {ticks_A: 1, ticks_R: 1}
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 2, ticks_R: 2}

  - description: a failing recovery fails the node at once
    xml: |
      <RecoveryNode name="RN" number_of_retries="3">
        <ScriptedStatus name="A" pattern="F"/>
        <ScriptedStatus name="R" pattern="F"/>
      </RecoveryNode>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 1, ticks_R: 1}

  - description: a running first child passes RUNNING through
    xml: |
      <RecoveryNode name="RN" number_of_retries="1">
        <ScriptedStatus name="A" pattern="RS"/>
        <ScriptedStatus name="R" pattern="S"/>
      </RecoveryNode>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {RN: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 2}
        absent: [ticks_R]

  - description: a skipped recovery fails the node without counting a retry
    why: Current Nav2 returns FAILURE and resets the index when the second child is SKIPPED.
    xml: |
      <RecoveryNode name="RN" number_of_retries="2">
        <ScriptedStatus name="A" pattern="F"/>
        <ScriptedStatus name="R" pattern="S" _skipIf="true"/>
      </RecoveryNode>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 1}
        absent: [ticks_R]
