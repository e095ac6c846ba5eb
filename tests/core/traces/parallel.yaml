node: Parallel
source: src/controls/parallel_node.cpp
cases:
  - description: default thresholds need every child to succeed; completed children are not re-ticked
    why: >
      success_count defaults to -1 (all children) and failure_count to 1. A completed child goes into
      completed_list_, keeps its status until the Parallel finishes, and is skipped on later ticks.
    xml: |
      <Parallel name="P">
        <ScriptedStatus name="A" pattern="RS"/>
        <ScriptedStatus name="B" pattern="S"/>
      </Parallel>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {P: RUNNING, A: RUNNING, B: SUCCESS}
        blackboard: {ticks_A: 1, ticks_B: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 2, ticks_B: 1}

  - description: reaching success_count halts the children still running
    why: The thresholds are checked after each child; on success resetChildren() halts RUNNING ones.
    xml: |
      <Parallel name="P" success_count="1" failure_count="1">
        <ScriptedStatus name="A" pattern="R"/>
        <ScriptedStatus name="B" pattern="RS"/>
      </Parallel>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {P: RUNNING, A: RUNNING, B: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 2, ticks_B: 2, halted_A: 1}

  - description: one failure with the default failure_count fails at once and halts the others
    xml: |
      <Parallel name="P">
        <ScriptedStatus name="A" pattern="R"/>
        <ScriptedStatus name="B" pattern="F"/>
      </Parallel>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 1, halted_A: 1}

  - description: too many failures to still succeed fails before failure_count is reached
    why: >
      With success_count=-1 all 3 children must succeed; after A fails (children_count - failure_count_)
      = 2 < 3, so the Parallel fails right after A although failure_count is 2. B and C are never ticked.
    xml: |
      <Parallel name="P" success_count="-1" failure_count="2">
        <ScriptedStatus name="A" pattern="F"/>
        <ScriptedStatus name="B" pattern="R"/>
        <ScriptedStatus name="C" pattern="S"/>
      </Parallel>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 1}
        absent: [ticks_B, ticks_C]

  - description: success_count 2 of 3 tolerates one failure
    xml: |
      <Parallel name="P" success_count="2" failure_count="2">
        <ScriptedStatus name="A" pattern="F"/>
        <ScriptedStatus name="B" pattern="RS"/>
        <ScriptedStatus name="C" pattern="RS"/>
      </Parallel>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {P: RUNNING, A: FAILURE, B: RUNNING, C: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1, ticks_C: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 2, ticks_C: 2}

  - description: failure_count -1 means every child must fail
    why: failureThreshold() = children + (-1) + 1 = 2; one failure of two does not end it.
    xml: |
      <Parallel name="P" success_count="1" failure_count="-1">
        <ScriptedStatus name="A" pattern="F"/>
        <ScriptedStatus name="B" pattern="RF"/>
      </Parallel>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {P: RUNNING, A: FAILURE, B: RUNNING}
        blackboard: {ticks_A: 1, ticks_B: 1}
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 2}

  - description: success_count -2 of three children needs two successes and stops early
    why: successThreshold() = 3 + (-2) + 1 = 2, reached after B; C is never ticked.
    xml: |
      <Parallel name="P" success_count="-2" failure_count="1">
        <ScriptedStatus name="A" pattern="S"/>
        <ScriptedStatus name="B" pattern="S"/>
        <ScriptedStatus name="C" pattern="R"/>
      </Parallel>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1, ticks_B: 1}
        absent: [ticks_C]

  - description: skipped children count toward a negative success_count
    why: >
      With success_threshold_ < 0 the test is success_count_ + skipped_count >= required. Skipped
      children are not in completed_list_, so A is evaluated (and skipped) again in tick 2.
    xml: |
      <Parallel name="P">
        <ScriptedStatus name="A" pattern="S" _skipIf="true"/>
        <ScriptedStatus name="B" pattern="RS"/>
      </Parallel>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {P: RUNNING, B: RUNNING}
        blackboard: {ticks_B: 1}
        absent: [ticks_A]
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_B: 2}
        absent: [ticks_A]

  - description: all children skipped with the default success_count gives SUCCESS, not SKIPPED
    why: >
      The in-loop test success_count_ + skipped_count >= successThreshold() (0 + 2 >= 2) fires after
      the last child, before the final "all skipped" check is reached.
    xml: |
      <Parallel name="P">
        <ScriptedStatus name="A" pattern="S" _skipIf="true"/>
        <ScriptedStatus name="B" pattern="S" _skipIf="true"/>
      </Parallel>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        absent: [ticks_A, ticks_B]

  - description: all children skipped with a positive success_count gives SKIPPED
    why: >
      A SKIPPED root has not completed, so the tick loop goes on, as BT.CPP's
      while (!isStatusCompleted(s)) s = tree.tickExactlyOnce(); nothing changes, so each tick is SKIPPED again.
    xml: |
      <Parallel name="P" success_count="1" failure_count="1">
        <ScriptedStatus name="A" pattern="S" _skipIf="true"/>
        <ScriptedStatus name="B" pattern="S" _skipIf="true"/>
      </Parallel>
    ticks: 3
    expect:
      - root: SKIPPED
        statuses: {P: RUNNING}
        absent: [ticks_A, ticks_B]
      - root: SKIPPED
        statuses: {P: RUNNING}
        absent: [ticks_A, ticks_B]
      - root: SKIPPED
        statuses: {P: RUNNING}
        absent: [ticks_A, ticks_B]
