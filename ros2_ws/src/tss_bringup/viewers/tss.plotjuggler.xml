<?xml version='1.0' encoding='UTF-8'?>
<!-- PlotJuggler layout of a TSS bag or live mission (File -> Load layout). Tensions [N] and
     libration angles [rad] of /tss/tether/state, deployed length [m] and winch velocity [m/s]. -->
<root>
  <tabbed_widget name="Main Window" parent="main_window">
    <Tab tab_name="TSS" containers="1">
      <Container>
        <DockSplitter orientation="-" sizes="0.333;0.333;0.334" count="3">
          <DockArea name="tension [N]">
            <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
              <range left="0" right="1" top="1" bottom="0"/>
              <limitY/>
              <curve name="/tss/tether/state/tension_master" color="#1f77b4"/>
              <curve name="/tss/tether/state/tension_subsatellite" color="#d62728"/>
            </plot>
          </DockArea>
          <DockArea name="libration [rad]">
            <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
              <range left="0" right="1" top="1" bottom="0"/>
              <limitY/>
              <curve name="/tss/tether/state/in_plane_angle" color="#1ac938"/>
              <curve name="/tss/tether/state/out_of_plane_angle" color="#ff7f0e"/>
            </plot>
          </DockArea>
          <DockArea name="length [m] and winch [m/s]">
            <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
              <range left="0" right="1" top="1" bottom="0"/>
              <limitY/>
              <curve name="/tss/tether/state/deployed_length" color="#9467bd"/>
              <curve name="/tss/winch/command/velocity" color="#17becf"/>
            </plot>
          </DockArea>
        </DockSplitter>
      </Container>
    </Tab>
    <currentTabIndex index="0"/>
  </tabbed_widget>
  <use_relative_time_offset enabled="1"/>
  <Plugins>
    <plugin ID="DataLoad ROS2 bags">
      <use_header_stamp value="true"/>
      <discard_large_arrays value="true"/>
      <max_array_size value="100"/>
      <boolean_strings_to_number value="true"/>
      <remove_suffix_from_strings value="true"/>
      <selected_topics value="/tss/tether/state;/tss/winch/command"/>
    </plugin>
    <plugin ID="ROS2 Topic Subscriber">
      <use_header_stamp value="true"/>
      <discard_large_arrays value="true"/>
      <max_array_size value="100"/>
      <boolean_strings_to_number value="true"/>
      <remove_suffix_from_strings value="true"/>
      <selected_topics value="/tss/tether/state;/tss/winch/command"/>
    </plugin>
  </Plugins>
  <previouslyLoaded_Datafiles/>
</root>
