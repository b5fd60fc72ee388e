# rosdep keys the rosdistro index does not have (pip packages), for `rosdep install` of this
# workspace on a stock ROS 2 install. Add them once:
#   echo "yaml file://$PWD/rosdep/sbot.yaml" | sudo tee /etc/ros/rosdep/sources.list.d/50-sbot.list
#   rosdep update
python3-dask-pip:
  debian:
    pip:
      packages: [dask]
  ubuntu:
    pip:
      packages: [dask]
python3-distributed-pip:
  debian:
    pip:
      packages: [distributed]
  ubuntu:
    pip:
      packages: [distributed]
python3-mcap-pip:
  debian:
    pip:
      packages: [mcap]
  ubuntu:
    pip:
      packages: [mcap]
python3-pybullet-pip:
  debian:
    pip:
      packages: [pybullet]
  ubuntu:
    pip:
      packages: [pybullet]
python3-rosbags-pip:
  debian:
    pip:
      packages: [rosbags]
  ubuntu:
    pip:
      packages: [rosbags]
