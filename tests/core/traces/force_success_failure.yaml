node: ForceSuccess, ForceFailure
source: include/behaviortree_cpp/decorators/force_success_node.h, force_failure_node.h
cases:
  - description: ForceSuccess turns FAILURE into SUCCESS
    xml: |
      <ForceSuccess name="FS">
        <ScriptedStatus name="A" pattern="F"/>
      </ForceSuccess>
    ticks: 3
    expect:
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 1}

  - description: ForceSuccess passes RUNNING through
    xml: |
      <ForceSuccess name="FS">
        <ScriptedStatus name="A" pattern="RF"/>
      </ForceSuccess>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {FS: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: SUCCESS
        statuses: {}
        blackboard: {ticks_A: 2}

  - description: ForceFailure turns SUCCESS into FAILURE
    xml: |
      <ForceFailure name="FF">
        <ScriptedStatus name="A" pattern="S"/>
      </ForceFailure>
    ticks: 3
    expect:
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 1}

  - description: ForceFailure passes RUNNING through
    xml: |
      <ForceFailure name="FF">
        <ScriptedStatus name="A" pattern="RS"/>
      </ForceFailure>
    ticks: 4
    expect:
      - root: RUNNING
        statuses: {FF: RUNNING, A: RUNNING}
        blackboard: {ticks_A: 1}
      - root: FAILURE
        statuses: {}
        blackboard: {ticks_A: 2}

  - description: ForceSuccess passes SKIPPED through
    why: >
      A SKIPPED root has not completed, so the tick loop goes on, as BT.CPP's
      while (!isStatusCompleted(s)) s = tree.tickExactlyOnce(); nothing changes, so each tick is SKIPPED again.
    xml: |
      <ForceSuccess name="FS">
        <ScriptedStatus name="A" pattern="F" _skipIf="true"/>
      </ForceSuccess>
    ticks: 3
    expect:
      - root: SKIPPED
        statuses: {FS: RUNNING}
        absent: [ticks_A]
      - root: SKIPPED
        statuses: {FS: RUNNING}
        absent: [ticks_A]
      - root: SKIPPED
        statuses: {FS: RUNNING}
        absent: [ticks_A]
