<?xml version="1.0" encoding="UTF-8"?>
<!--
  Pick up an object: the first half of the DREAM paper's task, alone ("pick up the hot dog").
  The runner writes the object's name to the root blackboard as {object}.
  Fetch is the pick-and-place task's own subtree, included rather than copied: find the object (memory, look
  around, explore), approach it, pick it up into the rear basket, and on a failed pickup reacquire or search
  again and approach once more.
  SUCCESS leaves the object in the basket, the arm stowed, {object_target} the last verified target.
-->
<root BTCPP_format="4" main_tree_to_execute="PickUp">

  <include path="pick_and_place.xml"/>

  <BehaviorTree ID="PickUp">
    <SubTree ID="Fetch" name="fetch" object="{object}" object_target="{object_target}"/>
  </BehaviorTree>

</root>
