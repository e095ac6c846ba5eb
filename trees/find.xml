<?xml version="1.0" encoding="UTF-8"?>
<!--
  Find an object ("find the tennis ball", "where is the blue mug"): the search of the DREAM paper, alone.
  The runner writes the object's name to the root blackboard as {object}.
  AcquireTarget is the pick-and-place task's own subtree, included rather than copied: the memory first
  (Localize); if it does not know, look around and ask again; then explore frontiers until it does.
  SUCCESS leaves {object_target} the verified target (position, image, caption); the robot does not drive to it
  (that is trees/go_to.xml).
-->
<root BTCPP_format="4" main_tree_to_execute="Find">

  <include path="pick_and_place.xml"/>

  <BehaviorTree ID="Find">
    <SubTree ID="AcquireTarget" name="find_object" query="{object}" target="{object_target}"/>
  </BehaviorTree>

</root>
