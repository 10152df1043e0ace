"""The swarm half of Buzz: messages, the out-queue, swarms, neighbours, stigmergy.

These modules hold the rules (REFERENCE §10-13, DECISIONS §3); the natives in
``buzzpy.stdlib`` expose them to scripts and the hosts move the messages.
"""
