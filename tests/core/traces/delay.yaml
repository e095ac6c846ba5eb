node: Delay
source: src/decorators/delay_node.cpp
cases:
  - description: the child is not ticked until the delay has passed
    why: >
      The first tick (t=0) starts a 250 ms timer and returns RUNNING; the ticks at 100 and 200 ms
      return RUNNING; the tick at 300 ms finds delay_complete_ and ticks the child.
    xml: |
      <Delay name="D" delay_msec="250">
        <ScriptedStatus name="A" pattern="S"/>
      </Delay>
    ticks: 8
    period_ms: 100
    expect:
      - root: RUNNING
        statuses: {D: RUNNING}
        absent: [ticks_A]
      - root: RUNNING
        statuses: {D: RUNNING}
        absent: [ticks_A]
      - root: RUNNING
        statuses: {D: RUNNING}
        absent: [ticks_A]
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1}

  - description: after the delay a running child is ticked every tick until it completes
    xml: |
      <Delay name="D" delay_msec="150">
        <ScriptedStatus name="A" pattern="RF"/>
      </Delay>
    ticks: 8
    period_ms: 100
    expect:
      - root: RUNNING
        statuses: {D: RUNNING}
        absent: [ticks_A]
      - root: RUNNING
        statuses: {D: RUNNING}
        absent: [ticks_A]
      - root: RUNNING
        statuses: {D: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 2}
