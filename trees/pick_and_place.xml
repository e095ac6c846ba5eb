<?xml version="1.0" encoding="UTF-8"?>
<!--
  Pick and place, as the DREAM paper runs it: Navigate, Pickup, Navigate, Place.
  The runner writes the parsed instruction to the root blackboard: {pick} and {place}.
  Recovery is tree structure (Nav2 style):
    - AcquireTarget: the memory first (Localize); if it does not know, look around where the robot stands and ask
      again; then explore frontiers until it does (once no frontier is left, look again where the memory is
      oldest: Revisit, our addition for a target moved onto furniture mapped before). LookAround, Explore and
      Revisit watch every new frame for the query and end as soon as one shows it.
    - ApproachTarget: navigate to a docking point; when the target is not where memory said (a human moved
      it), Reacquire it nearby, or explore again, then navigate again.
    - a failed Pickup or Place (or an approach that gave up) is followed by Reacquire, or by a new search when
      the target is not near its cached place any more, and a new approach. A recovery that fails ends the
      RecoveryNode (Nav2's semantics), so each recovery here is itself a Fallback down to the search.
-->
<root BTCPP_format="4" main_tree_to_execute="PickAndPlace">

  <BehaviorTree ID="PickAndPlace">
    <Sequence name="pick_and_place">
      <SubTree ID="Fetch" name="fetch" object="{pick}" object_target="{pick_target}"/>
      <SubTree ID="Deliver" name="deliver" container="{place}" container_target="{place_target}" object="{pick}"/>
    </Sequence>
  </BehaviorTree>

  <BehaviorTree ID="Fetch">
    <Sequence name="fetch_sequence">
      <SubTree ID="AcquireTarget" name="find_object" query="{object}" target="{object_target}"/>
      <RecoveryNode name="pickup_with_recovery" number_of_retries="2">
        <Sequence name="approach_and_pick">
          <SubTree ID="ApproachTarget" name="navigate_to_object" query="{object}" target="{object_target}"/>
          <Pickup name="pickup" query="{object}" target="{object_target}"/>
        </Sequence>
        <Fallback name="find_object_again">
          <Reacquire name="reacquire_object" query="{object}" target="{object_target}"/>
          <SubTree ID="AcquireTarget" name="search_object_again" query="{object}" target="{object_target}"/>
        </Fallback>
      </RecoveryNode>
    </Sequence>
  </BehaviorTree>

  <BehaviorTree ID="Deliver">
    <Sequence name="deliver_sequence">
      <SubTree ID="AcquireTarget" name="find_container" query="{container}" target="{container_target}"/>
      <RecoveryNode name="place_with_recovery" number_of_retries="2">
        <Sequence name="approach_and_place">
          <SubTree ID="ApproachTarget" name="navigate_to_container" query="{container}" target="{container_target}"/>
          <Place name="place" query="{container}" target="{container_target}" object="{object}"/>
        </Sequence>
        <Fallback name="find_container_again">
          <Reacquire name="reacquire_container" query="{container}" target="{container_target}"/>
          <SubTree ID="AcquireTarget" name="search_container_again" query="{container}" target="{container_target}"/>
        </Fallback>
      </RecoveryNode>
    </Sequence>
  </BehaviorTree>

  <BehaviorTree ID="AcquireTarget">
    <Fallback name="acquire">
      <Localize name="localize" query="{query}" target="{target}"/>
      <Sequence name="look_first">
        <LookAround name="look_around" query="{query}" target="{target}"/>
        <Localize name="localize_after_look" query="{query}" target="{target}"/>
      </Sequence>
      <RetryUntilSuccessful name="explore_until_found" num_attempts="30">
        <Sequence name="explore_step">
          <Fallback name="explore_or_revisit">
            <Explore name="explore" query="{query}" target="{target}" min_goal_distance="0.85"
                     error_code="{explore_failure}"/>
            <Revisit name="revisit" query="{query}" target="{target}" min_goal_distance="0.85"
                     _skipIf="explore_failure != 'no_frontier'"/>
          </Fallback>
          <Localize name="localize_after_explore" query="{query}" target="{target}"/>
        </Sequence>
      </RetryUntilSuccessful>
    </Fallback>
  </BehaviorTree>

  <BehaviorTree ID="ApproachTarget">
    <RecoveryNode name="approach" number_of_retries="3">
      <Navigate name="navigate" query="{query}" target="{target}" docking_distance="0.85" horizon_waypoints="16"/>
      <Fallback name="reacquire_or_explore">
        <Reacquire name="reacquire" query="{query}" target="{target}" focus_radius="2.0" stale_distance="0.5"/>
        <SubTree ID="AcquireTarget" name="explore_again" query="{query}" target="{target}"/>
      </Fallback>
    </RecoveryNode>
  </BehaviorTree>

</root>
