<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>nao_bringup</name>
  <version>0.1.0</version>
  <description>Orchestrator (our launch), system files, mission runner, the nao CLI and bag tools of the NAO humanoid stack.</description>
  <maintainer email="maintainers@nao-stack.example.org">NAO stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>nao_msgs</exec_depend>
  <exec_depend>nao_sim</exec_depend>
  <exec_depend>nao_description</exec_depend>
  <exec_depend>nao_walking</exec_depend>
  <exec_depend>nao_footstep_planner</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>nao_common</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosidl_parser</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>nao_mapping</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-mcap-pip</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <!-- '-pip' keys: PyPI-only packages (requirements.lock pins them for make setup) -->
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
