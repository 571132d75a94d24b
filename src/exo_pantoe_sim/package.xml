<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>exo_pantoe_sim</name>
  <version>0.1.0</version>
  <description>Simulation models for EXO-PANTOE 1: the SEA plant, the wearer and foot-sensor model (the `sim` hardware backend), and the paper's passivity-based walker.</description>
  <maintainer email="dev@exo-pantoe.org">exo_pantoe developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>exo_pantoe_control</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
