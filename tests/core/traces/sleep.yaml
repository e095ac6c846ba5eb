node: Sleep
source: src/actions/sleep_node.cpp
cases:
  - description: RUNNING until msec have passed since the first tick
    why: onStart (t=0) arms a 250 ms timer; onRunning returns SUCCESS once it has fired (the tick at 300 ms).
    xml: |
      <Sleep name="Sl" msec="250"/>
    ticks: 8
    period_ms: 100
    expect:
      - root: RUNNING
        statuses: {Sl: RUNNING}
      - root: RUNNING
        statuses: {Sl: RUNNING}
      - root: RUNNING
        statuses: {Sl: RUNNING}
      - root: SUCCESS
        statuses: {}

  - description: msec 0 succeeds at once
    xml: |
      <Sleep name="Sl" msec="0"/>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}

  - description: a halted Sleep starts a new full wait when ticked again
    why: onHalted cancels the timer; the next tick is an onStart at 200 ms with a deadline of 350 ms.
    xml: |
      <ReactiveSequence name="RS">
        <ScriptedStatus name="C" pattern="SRSSS"/>
        <Sleep name="Sl" msec="150"/>
      </ReactiveSequence>
    ticks: 8
    period_ms: 100
    expect:
      - root: RUNNING
        statuses: {RS: RUNNING, Sl: RUNNING}
      - root: RUNNING
        statuses: {RS: RUNNING, C: RUNNING}
      - root: RUNNING
        statuses: {RS: RUNNING, Sl: RUNNING}
      - root: RUNNING
        statuses: {RS: RUNNING, Sl: RUNNING}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_C: 5}
