node: RetryUntilSuccessful
source: src/decorators/retry_node.cpp
cases:
  - description: one attempt per tick when the child fails synchronously
    why: >
      After a FAILURE of a child that was IDLE before the tick, tick() returns RUNNING
      (requiresWakeUp() && prev_status == IDLE && do_loop); every Tree node has the wake-up instance.
      The last attempt does not return early: do_loop is false, so it returns FAILURE.
    xml: |
      <RetryUntilSuccessful name="R" num_attempts="3">
        <ScriptedStatus name="A" pattern="F"/>
      </RetryUntilSuccessful>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {R: RUNNING}
        blackboard: {ticks_A: 1}
      - root: RUNNING
        statuses: {R: RUNNING}
        blackboard: {ticks_A: 2}
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 3}

  - description: success on the second attempt
    xml: |
      <RetryUntilSuccessful name="R" num_attempts="3">
        <ScriptedStatus name="A" pattern="FS"/>
      </RetryUntilSuccessful>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {R: RUNNING}
        blackboard: {ticks_A: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 2}

  - description: a child that was RUNNING and fails is retried within the same tick
    why: >
      In tick 2 A was RUNNING before the tick, so the early return is skipped and the while loop ticks
      A again at once (it answers R). In tick 3 the second failure exhausts num_attempts.
    xml: |
      <RetryUntilSuccessful name="R" num_attempts="2">
        <ScriptedStatus name="A" pattern="RF"/>
      </RetryUntilSuccessful>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {R: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: RUNNING
        statuses: {R: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 3}
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 4}
        absent: [halted_A]

  - description: num_attempts -1 retries forever
    xml: |
      <RetryUntilSuccessful name="R" num_attempts="-1">
        <ScriptedStatus name="A" pattern="FFFFS"/>
      </RetryUntilSuccessful>
    ticks: 8
    expect:
      - root: RUNNING
        blackboard: {ticks_A: 1}
      - root: RUNNING
        blackboard: {ticks_A: 2}
      - root: RUNNING
        blackboard: {ticks_A: 3}
      - root: RUNNING
        statuses: {R: RUNNING}
        blackboard: {ticks_A: 4}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 5}

  - description: the attempt counter starts again after a success
    why: On SUCCESS try_count_ = 0, so the second run again gets two attempts.
    xml: |
      <KeepRunningUntilFailure name="K">
        <RetryUntilSuccessful name="R" num_attempts="2">
          <ScriptedStatus name="A" pattern="FSFF"/>
        </RetryUntilSuccessful>
      </KeepRunningUntilFailure>
    ticks: 6
    expect:
      - root: RUNNING
        statuses: {K: RUNNING, R: RUNNING}
        blackboard: {ticks_A: 1}
      - root: RUNNING
        statuses: {K: RUNNING}
        blackboard: {ticks_A: 2}
      - root: RUNNING
        statuses: {K: RUNNING, R: RUNNING}
        blackboard: {ticks_A: 3}
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 4}

  - description: a skipped child makes the Retry SKIPPED
    why: >
      A SKIPPED root has not completed, so the tick loop goes on, as BT.CPP's
      while (!isStatusCompleted(s)) s = tree.tickExactlyOnce(); nothing changes, so each tick is SKIPPED again.
    xml: |
      <RetryUntilSuccessful name="R" num_attempts="3">
        <ScriptedStatus name="A" pattern="F" _skipIf="true"/>
      </RetryUntilSuccessful>
    ticks: 3
    expect:
      - root: SKIPPED
        statuses: {R: RUNNING}
        absent: [ticks_A]
      - root: SKIPPED
        statuses: {R: RUNNING}
        absent: [ticks_A]
      - root: SKIPPED
        statuses: {R: RUNNING}
        absent: [ticks_A]
