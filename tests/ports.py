"""A stand-in system for role checks: vector ports of given names and sizes."""

from pydrake.systems.framework import LeafSystem


class Ports(LeafSystem):
    """A system with the given vector inputs and outputs (name → size)."""

    def __init__(self, inputs, outputs):
        super().__init__()
        for name, size in inputs.items():
            self.DeclareVectorInputPort(name, size)
        for name, size in outputs.items():
            self.DeclareVectorOutputPort(name, size, lambda context, output: None)
