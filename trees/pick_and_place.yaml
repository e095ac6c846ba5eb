BTCPP_format: 4
main_tree_to_execute: PickAndPlace
trees:
  PickAndPlace:
    Sequence:
      name: pick_and_place
      children:
      - SubTree:
          ID: Fetch
          name: fetch
          object: '{pick}'
          object_target: '{pick_target}'
      - SubTree:
          ID: Deliver
          name: deliver
          container: '{place}'
          container_target: '{place_target}'
          object: '{pick}'
  Fetch:
    Sequence:
      name: fetch_sequence
      children:
      - SubTree:
          ID: AcquireTarget
          name: find_object
          query: '{object}'
          target: '{object_target}'
      - RecoveryNode:
          name: pickup_with_recovery
          number_of_retries: '2'
          children:
          - Sequence:
              name: approach_and_pick
              children:
              - SubTree:
                  ID: ApproachTarget
                  name: navigate_to_object
                  query: '{object}'
                  target: '{object_target}'
              - Pickup:
                  name: pickup
                  query: '{object}'
                  target: '{object_target}'
          - Fallback:
              name: find_object_again
              children:
              - Reacquire:
                  name: reacquire_object
                  query: '{object}'
                  target: '{object_target}'
              - SubTree:
                  ID: AcquireTarget
                  name: search_object_again
                  query: '{object}'
                  target: '{object_target}'
  Deliver:
    Sequence:
      name: deliver_sequence
      children:
      - SubTree:
          ID: AcquireTarget
          name: find_container
          query: '{container}'
          target: '{container_target}'
      - RecoveryNode:
          name: place_with_recovery
          number_of_retries: '2'
          children:
          - Sequence:
              name: approach_and_place
              children:
              - SubTree:
                  ID: ApproachTarget
                  name: navigate_to_container
                  query: '{container}'
                  target: '{container_target}'
              - Place:
                  name: place
                  query: '{container}'
                  target: '{container_target}'
                  object: '{object}'
          - Fallback:
              name: find_container_again
              children:
              - Reacquire:
                  name: reacquire_container
                  query: '{container}'
                  target: '{container_target}'
              - SubTree:
                  ID: AcquireTarget
                  name: search_container_again
                  query: '{container}'
                  target: '{container_target}'
  AcquireTarget:
    Fallback:
      name: acquire
      children:
      - Localize:
          name: localize
          query: '{query}'
          target: '{target}'
      - Sequence:
          name: look_first
          children:
          - LookAround:
              name: look_around
              query: '{query}'
              target: '{target}'
          - Localize:
              name: localize_after_look
              query: '{query}'
              target: '{target}'
      - RetryUntilSuccessful:
          name: explore_until_found
          num_attempts: '30'
          children:
          - Sequence:
              name: explore_step
              children:
              - Fallback:
                  name: explore_or_revisit
                  children:
                  - Explore:
                      name: explore
                      query: '{query}'
                      target: '{target}'
                      min_goal_distance: '0.85'
                      error_code: '{explore_failure}'
                  - Revisit:
                      name: revisit
                      query: '{query}'
                      target: '{target}'
                      min_goal_distance: '0.85'
                      _skipIf: explore_failure != 'no_frontier'
              - Localize:
                  name: localize_after_explore
                  query: '{query}'
                  target: '{target}'
  ApproachTarget:
    RecoveryNode:
      name: approach
      number_of_retries: '3'
      children:
      - Navigate:
          name: navigate
          query: '{query}'
          target: '{target}'
          docking_distance: '0.85'
          horizon_waypoints: '16'
      - Fallback:
          name: reacquire_or_explore
          children:
          - Reacquire:
              name: reacquire
              query: '{query}'
              target: '{target}'
              focus_radius: '2.0'
              stale_distance: '0.5'
          - SubTree:
              ID: AcquireTarget
              name: explore_again
              query: '{query}'
              target: '{target}'
