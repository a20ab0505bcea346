"""Launch the drill_twin node with its parameter file (on a ROS 2 machine):

    ros2 launch drill_twin drill_twin.launch.py [params_file:=FILE] [scene_file:=FILE] [use_sim_time:=true]
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node


def generate_launch_description():
    share = get_package_share_directory("drill_twin")
    params_file = LaunchConfiguration("params_file")
    scene_file = LaunchConfiguration("scene_file")
    use_sim_time = LaunchConfiguration("use_sim_time")
    args = [
        DeclareLaunchArgument("params_file", default_value=os.path.join(share, "config", "drill_twin.yaml"),
                              description="ROS 2 params file of the node"),
        DeclareLaunchArgument("scene_file", default_value="",
                              description="scene YAML; empty: the params file's scene_file"),
        DeclareLaunchArgument("use_sim_time", default_value="false"),
    ]
    common = dict(package="drill_twin", executable="drill_twin_node", name="drill_twin", output="screen",
                  emulate_tty=True)
    with_scene = Node(**common, parameters=[params_file, {"scene_file": scene_file,
                                                          "use_sim_time": use_sim_time}],
                      condition=IfCondition(PythonExpression(["'", scene_file, "' != ''"])))
    without_scene = Node(**common, parameters=[params_file, {"use_sim_time": use_sim_time}],
                         condition=IfCondition(PythonExpression(["'", scene_file, "' == ''"])))
    return LaunchDescription([*args, with_scene, without_scene])
