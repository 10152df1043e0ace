"""Robot behaviours the host gives scripts as natives (the paper ran these as ROS nodes).

Each is a small class with a frozen ``Params`` dataclass and a ``step(...)`` that maps
readings to a motion command; none knows the simulator, the VM or the network, so the
same code can run on a real robot and is tested on its own.
"""
