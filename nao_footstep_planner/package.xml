<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>nao_footstep_planner</name>
  <version>0.1.0</version>
  <description>Footstep planning: lattice with reachability map and adaptive expansion, A*/weighted A*/ARA*, aborting local planner, 2D / height-map / inverse-height-map collision checks; the planner node.</description>
  <maintainer email="maintainers@nao-stack.example.org">NAO stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>nao_common</exec_depend>
  <exec_depend>nao_msgs</exec_depend>
  <exec_depend>nao_description</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
