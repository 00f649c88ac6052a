<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>sat_campaign</name>
  <version>0.1.0</version>
  <description>Accuracy campaigns of paper A: error budget (method steps 1-4, eq. (12)) and Monte Carlo on the pitch model and the three-axis simulation, batched and distributed on Dask.</description>
  <maintainer email="dev@satsim.invalid">satsim developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>sat_common</exec_depend>
  <exec_depend>sat_dynamics</exec_depend>
  <exec_depend>sat_sensors</exec_depend>
  <exec_depend>sat_controller</exec_depend>
  <exec_depend>sat_sim</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
