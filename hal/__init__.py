"""buzzpy.hal: the hardware layer. The same VM, swarm runtime and mission natives as the
simulator, on real robots: Zenoh for the swarm's packets and the sensors other drivers
publish, a framed serial protocol for the differential-drive base.

Modules: ``config`` (robot.toml), ``host`` (the control loop), ``zenoh_medium`` (packets,
envelopes, keys), ``neighbours`` (range and bearing sources), ``zenoh_devices`` (sensor
feeds), ``frames`` and ``serial_base`` (the base's protocol and its host side),
``fake_base`` (a base on a pseudo-terminal), ``hil`` (hardware in the loop).
"""
