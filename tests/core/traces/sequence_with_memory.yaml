node: SequenceWithMemory
source: src/controls/sequence_with_memory_node.cpp
cases:
  - description: each success of a child that was IDLE ends the tick (wake-up early return)
    why: >
      Unlike Sequence, SequenceWithMemory has no asynch_ guard: after a SUCCESS it returns RUNNING
      when requiresWakeUp() && prev_status == IDLE && more children remain. In a Tree every node has
      the wake-up instance (Tree::initialize), and tickExactlyOnce does not re-tick on the signal.
      After the last child there is no early return, so three synchronous children take three ticks.
    xml: |
      <SequenceWithMemory name="W">
        <ScriptedStatus name="A" pattern="S"/>
        <ScriptedStatus name="B" pattern="S"/>
        <ScriptedStatus name="C" pattern="S"/>
      </SequenceWithMemory>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {W: RUNNING, A: SUCCESS}
        blackboard: {ticks_A: 1}
        absent: [ticks_B, ticks_C]
      - root: RUNNING
        statuses: {W: RUNNING, A: SUCCESS, B: SUCCESS}
        blackboard: {ticks_A: 1, ticks_B: 1}
        absent: [ticks_C]
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 1, ticks_C: 1}

  - description: a running child resumes and no early return follows a child that was RUNNING
    xml: |
      <SequenceWithMemory name="W">
        <ScriptedStatus name="A" pattern="S"/>
        <ScriptedStatus name="B" pattern="RS"/>
      </SequenceWithMemory>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {W: RUNNING, A: SUCCESS}
        blackboard: {ticks_A: 1}
      - root: RUNNING
        statuses: {W: RUNNING, A: SUCCESS, B: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 2}

  - description: after a failure the index is kept, so a retry resumes at the failed child
    why: >
      On FAILURE only children from current_child_idx_ on are halted ("DO NOT reset current_child_idx_
      on failure"); A keeps SUCCESS. Retry counts the failure but does not return early because the
      SequenceWithMemory was RUNNING before that tick, so it re-ticks it at once: B succeeds and A is
      never ticked again.
    xml: |
      <RetryUntilSuccessful name="R" num_attempts="3">
        <SequenceWithMemory name="W">
          <ScriptedStatus name="A" pattern="S"/>
          <ScriptedStatus name="B" pattern="FS"/>
        </SequenceWithMemory>
      </RetryUntilSuccessful>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {R: RUNNING, W: RUNNING, A: SUCCESS}
        blackboard: {ticks_A: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 2}

  - description: a halted SequenceWithMemory keeps its index
    why: >
      SequenceWithMemory::halt() does not reset current_child_idx_ (the line is commented out), so
      after the ReactiveSequence halts it in tick 2 (ControlNode::halt resets A to IDLE) it resumes at
      B; A is ticked only once. B had not started when W was halted, so no halt is counted.
    xml: |
      <ReactiveSequence name="RS">
        <ScriptedStatus name="C" pattern="SRSS"/>
        <SequenceWithMemory name="W">
          <ScriptedStatus name="A" pattern="S"/>
          <ScriptedStatus name="B" pattern="RS"/>
        </SequenceWithMemory>
      </ReactiveSequence>
    ticks: 6
    expect:
      - root: RUNNING
        statuses: {RS: RUNNING, W: RUNNING, A: SUCCESS}
        blackboard: {ticks_A: 1, ticks_C: 1}
        absent: [ticks_B]
      - root: RUNNING
        statuses: {RS: RUNNING, C: RUNNING}
        blackboard: {ticks_A: 1, ticks_C: 2}
        absent: [ticks_B]
      - root: RUNNING
        statuses: {RS: RUNNING, W: RUNNING, B: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1, ticks_C: 3}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 2, ticks_C: 4}
        absent: [halted_B]

  - description: skipped children are passed over without an early return
    why: The SKIPPED case increments the index without the wake-up check; B is then the last child.
    xml: |
      <SequenceWithMemory name="W">
        <ScriptedStatus name="A" pattern="S" _skipIf="true"/>
        <ScriptedStatus name="B" pattern="S"/>
      </SequenceWithMemory>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_B: 1}
        absent: [ticks_A]

  - description: all children skipped makes it SKIPPED and leaves it RUNNING
    why: >
      A SKIPPED root has not completed, so the tick loop goes on, as BT.CPP's
      while (!isStatusCompleted(s)) s = tree.tickExactlyOnce(); nothing changes, so each tick is SKIPPED again.
    xml: |
      <SequenceWithMemory name="W">
        <ScriptedStatus name="A" pattern="S" _skipIf="true"/>
        <ScriptedStatus name="B" pattern="S" _skipIf="true"/>
      </SequenceWithMemory>
    ticks: 3
    expect:
      - root: SKIPPED
        statuses: {W: RUNNING}
        absent: [ticks_A, ticks_B]
      - root: SKIPPED
        statuses: {W: RUNNING}
        absent: [ticks_A, ticks_B]
      - root: SKIPPED
        statuses: {W: RUNNING}
        absent: [ticks_A, ticks_B]
