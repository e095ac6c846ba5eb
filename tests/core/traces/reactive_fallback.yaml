node: ReactiveFallback
source: src/controls/reactive_fallback.cpp
cases:
  - description: a condition that succeeds halts the running fallback child
    xml: |
      <ReactiveFallback name="RF">
        <ScriptedStatus name="C" pattern="FFS"/>
        <ScriptedStatus name="A" pattern="R"/>
      </ReactiveFallback>
    ticks: 5
    expect:
      - root: RUNNING
        statuses: {RF: RUNNING, A: RUNNING}
        blackboard: {ticks_C: 1, ticks_A: 1}
      - root: RUNNING
        statuses: {RF: RUNNING, A: RUNNING}
        blackboard: {ticks_C: 2, ticks_A: 2}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_C: 3, ticks_A: 2, halted_A: 1}

  - description: all children failing gives FAILURE
    xml: |
      <ReactiveFallback name="RF">
        <ScriptedStatus name="C" pattern="F"/>
        <ScriptedStatus name="A" pattern="RF"/>
      </ReactiveFallback>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {RF: RUNNING, A: RUNNING}
        blackboard: {ticks_C: 1, ticks_A: 1}
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_C: 2, ticks_A: 2}
        absent: [halted_A]

  - description: an earlier child turning RUNNING halts the later running child
    xml: |
      <ReactiveFallback name="RF">
        <ScriptedStatus name="C" pattern="FR"/>
        <ScriptedStatus name="A" pattern="R"/>
      </ReactiveFallback>
    ticks: 2
    expect:
      - root: RUNNING
        statuses: {RF: RUNNING, A: RUNNING}
        blackboard: {ticks_C: 1, ticks_A: 1}
      - root: RUNNING
        statuses: {RF: RUNNING, C: RUNNING}
        blackboard: {ticks_C: 2, ticks_A: 1, halted_A: 1}

  - description: a skipped child does not count, a failing one decides
    xml: |
      <ReactiveFallback name="RF">
        <ScriptedStatus name="C" pattern="S" _skipIf="true"/>
        <ScriptedStatus name="A" pattern="F"/>
      </ReactiveFallback>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 1}
        absent: [ticks_C]

  - description: all children skipped makes it SKIPPED and leaves it RUNNING
    why: >
      A SKIPPED root has not completed, so the tick loop goes on, as BT.CPP's
      while (!isStatusCompleted(s)) s = tree.tickExactlyOnce(); nothing changes, so each tick is SKIPPED again.
    xml: |
      <ReactiveFallback name="RF">
        <ScriptedStatus name="C" pattern="S" _skipIf="true"/>
        <ScriptedStatus name="A" pattern="S" _skipIf="true"/>
      </ReactiveFallback>
    ticks: 3
    expect:
      - root: SKIPPED
        statuses: {RF: RUNNING}
        absent: [ticks_A, ticks_C]
      - root: SKIPPED
        statuses: {RF: RUNNING}
        absent: [ticks_A, ticks_C]
      - root: SKIPPED
        statuses: {RF: RUNNING}
        absent: [ticks_A, ticks_C]
