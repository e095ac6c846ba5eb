<?xml version="1.0" encoding="UTF-8"?>
<!--
  Go to an object: the navigation stage of the DREAM paper's task, alone (what `dream-bt bench navigation`
  runs). The runner, or the benchmark, writes the object's name to the root blackboard as {object}.
  The subtrees are those of the pick-and-place task, included rather than copied so that both tasks always
  navigate the same way:
    - AcquireTarget: the memory first (Localize); if it does not know, look around and ask again; then explore
      frontiers until it does.
    - ApproachTarget: navigate to a docking point; when the target is not where memory said (a human moved
      it), Reacquire it nearby, or explore again, then navigate again.
  SUCCESS leaves the base stopped at a docking point facing the object, {object_target} the last verified target.
-->
<root BTCPP_format="4" main_tree_to_execute="GoTo">

  <include path="pick_and_place.xml"/>

  <BehaviorTree ID="GoTo">
    <Sequence name="go_to">
      <SubTree ID="AcquireTarget" name="find_object" query="{object}" target="{object_target}"/>
      <SubTree ID="ApproachTarget" name="navigate_to_object" query="{object}" target="{object_target}"/>
    </Sequence>
  </BehaviorTree>

</root>
