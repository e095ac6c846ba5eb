<?xml version="1.0" encoding="UTF-8"?>
<!-- The interfaces of the custom nodes that BehaviorTree.CPP's tutorials and examples register in C++,
     written as a Groot2 palette so their trees validate and render here (ports and types only). -->
<root BTCPP_format="4">
  <TreeNodesModel>
    <Action ID="SaySomething"><input_port name="message" type="std::string"/></Action>
    <Action ID="SaySomething2"><input_port name="message" type="std::string"/></Action>
    <Action ID="ThinkWhatToSay"><output_port name="text" type="std::string"/></Action>
    <Action ID="SayHello"/>
    <Action ID="MoveBase"><input_port name="goal" type="Pose2D"/></Action>
    <Condition ID="CheckBattery"/>
    <Condition ID="BatteryOK"/>
    <Condition ID="CheckTemperature"/>
    <Action ID="OpenGripper"/>
    <Action ID="CloseGripper"/>
    <Action ID="ApproachObject"/>
    <Condition ID="IsDoorClosed"/>
    <Action ID="OpenDoor"/>
    <Action ID="PickLock"/>
    <Action ID="SmashDoor"/>
    <Action ID="PassThroughDoor"/>
    <Action ID="CalculateGoal"><output_port name="goal" type="Position2D"/></Action>
    <Action ID="PrintTarget"><input_port name="target" type="Position2D"/></Action>
    <Action ID="PushIntoVector">
      <inout_port name="vector" type="std::vector&lt;int&gt;"/>
      <input_port name="value" type="int"/>
    </Action>
    <Action ID="PrintNumber">
      <input_port name="val" type="int"/>
      <input_port name="value" type="double"/>
    </Action>
    <Action ID="Action_A"/>
    <Action ID="Action_B"/>
    <Action ID="NodeWithDefaultPoints">
      <input_port name="input" type="Point2D"/>
      <input_port name="pointA" type="Point2D" default="1,2"/>
      <input_port name="pointB" type="Point2D" default="{point}"/>
    </Action>
    <Action ID="UpdatePosition">
      <output_port name="pos" type="Position2D"/>
      <output_port name="vec_double" type="std::vector&lt;double&gt;"/>
      <output_port name="vec_string" type="std::vector&lt;std::string&gt;"/>
      <output_port name="waypoints" type="std::deque&lt;Position2D&gt;"/>
    </Action>
    <Decorator ID="LoopPose">
      <input_port name="queue" type="SharedQueue&lt;Pose2D&gt;"/>
      <output_port name="value" type="Pose2D"/>
    </Decorator>
    <Decorator ID="LoopDouble">
      <input_port name="queue" type="SharedQueue&lt;double&gt;"/>
      <output_port name="value" type="double"/>
    </Decorator>
    <Action ID="GenerateWaypoints"><output_port name="waypoints" type="SharedQueue&lt;Pose2D&gt;"/></Action>
    <Action ID="UseWaypoint"><input_port name="waypoint" type="Pose2D"/></Action>
    <Action ID="CreateCat"><output_port name="animal" type="Cat"/></Action>
    <Action ID="CreateSphynx"><output_port name="animal" type="Sphynx"/></Action>
    <Action ID="SayHi"><input_port name="animal" type="Animal"/></Action>
    <Action ID="CheckStatus"/>
    <Action ID="SayStuff"/>
  </TreeNodesModel>
</root>
