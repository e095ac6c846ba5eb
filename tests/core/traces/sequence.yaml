node: Sequence
source: src/controls/sequence_node.cpp
cases:
  - description: all children succeed within one tick
    why: >
      Sequence (not AsyncSequence) has asynch_=false, so the wake-up early return is never taken and
      synchronous children are ticked in a loop within the tick. On completion resetChildren() sets them
      IDLE, and Tree::tickRoot resets the completed root to IDLE.
    xml: |
      <Sequence name="S">
        <ScriptedStatus name="A" pattern="S"/>
        <ScriptedStatus name="B" pattern="S"/>
        <ScriptedStatus name="C" pattern="S"/>
      </Sequence>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 1, ticks_C: 1}

  - description: a running child keeps the index and earlier children are not re-ticked
    why: current_child_idx_ stays on the RUNNING child; completed children keep their SUCCESS status until the end.
    xml: |
      <Sequence name="S">
        <ScriptedStatus name="A" pattern="S"/>
        <ScriptedStatus name="B" pattern="RS"/>
        <ScriptedStatus name="C" pattern="S"/>
      </Sequence>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {S: RUNNING, A: SUCCESS, B: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1}
        absent: [ticks_C]
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 2, ticks_C: 1}

  - description: a failing child ends the tick with FAILURE and later children are not ticked
    xml: |
      <Sequence name="S">
        <ScriptedStatus name="A" pattern="S"/>
        <ScriptedStatus name="B" pattern="F"/>
        <ScriptedStatus name="C" pattern="S"/>
      </Sequence>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 1}
        absent: [ticks_C]

  - description: after a failure the next run starts again from the first child
    why: >
      On FAILURE Sequence calls resetChildren() and sets current_child_idx_=0. The Retry parent
      returns RUNNING after the failure because the Sequence was IDLE before the tick and every
      node of a Tree has the wake-up instance (retry_node.cpp, requiresWakeUp()).
    xml: |
      <RetryUntilSuccessful name="R" num_attempts="3">
        <Sequence name="S">
          <ScriptedStatus name="A" pattern="S"/>
          <ScriptedStatus name="B" pattern="FS"/>
        </Sequence>
      </RetryUntilSuccessful>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {R: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 2, ticks_B: 2}

  - description: a skipped child is passed over
    xml: |
      <Sequence name="S">
        <ScriptedStatus name="A" pattern="S"/>
        <ScriptedStatus name="B" pattern="S" _skipIf="true"/>
        <ScriptedStatus name="C" pattern="S"/>
      </Sequence>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1, ticks_C: 1}
        absent: [ticks_B]

  - description: all children skipped makes the Sequence SKIPPED and it is left RUNNING
    why: >
      skipped_count_ == children_count so tick() returns SKIPPED. tick() had already called
      setStatus(RUNNING); TreeNode::executeTick never stores SKIPPED ("preserve the IDLE state if
      skipped") and Tree::tickRoot only resets a completed root, so the Sequence still reports RUNNING.
      A SKIPPED root has not completed, so the tick loop goes on, as BT.CPP's
      while (!isStatusCompleted(s)) s = tree.tickExactlyOnce(); nothing changes, so each tick is SKIPPED again.
    xml: |
      <Sequence name="S">
        <ScriptedStatus name="A" pattern="S" _skipIf="true"/>
        <ScriptedStatus name="B" pattern="S" _skipIf="true"/>
      </Sequence>
    ticks: 3
    expect:
      - root: SKIPPED
        statuses: {S: RUNNING}
        absent: [ticks_A, ticks_B]
      - root: SKIPPED
        statuses: {S: RUNNING}
        absent: [ticks_A, ticks_B]
      - root: SKIPPED
        statuses: {S: RUNNING}
        absent: [ticks_A, ticks_B]

  - description: a halted Sequence starts again from its first child
    why: >
      SequenceNode::halt() sets current_child_idx_=0 before ControlNode::halt(). The ReactiveSequence
      halts it when its first child turns RUNNING (tick 2); B was RUNNING so it counts a halt.
    xml: |
      <ReactiveSequence name="RS">
        <ScriptedStatus name="C" pattern="SRSS"/>
        <Sequence name="S">
          <ScriptedStatus name="A" pattern="S"/>
          <ScriptedStatus name="B" pattern="RRS"/>
        </Sequence>
      </ReactiveSequence>
    ticks: 6
    expect:
      - root: RUNNING
        statuses: {RS: RUNNING, S: RUNNING, A: SUCCESS, B: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1, ticks_C: 1}
      - root: RUNNING
        statuses: {RS: RUNNING, C: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1, ticks_C: 2, halted_B: 1}
      - root: RUNNING
        statuses: {RS: RUNNING, S: RUNNING, A: SUCCESS, B: RUNNING}
        blackboard: {ticks_A: 2, ticks_B: 2, ticks_C: 3, halted_B: 1}
      - root: RUNNING
        statuses: {RS: RUNNING, S: RUNNING, A: SUCCESS, B: RUNNING}
        blackboard: {ticks_A: 2, ticks_B: 3, ticks_C: 4, halted_B: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 2, ticks_B: 4, ticks_C: 5, halted_B: 1}
