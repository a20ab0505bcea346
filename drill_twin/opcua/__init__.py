"""OPC UA endpoint of the twin (asyncua): outputs, setpoints and diagnostics for rig control systems.

Layer between bag/ and ros/: the node (ros/node.py) starts an endpoint (endpoint_for: OpcUaProcess, a
child process, or OpcUaEndpoint, a thread of the node) and hands it each frame's outputs; the server runs
in its own event loop and never holds up the solver loop."""
from drill_twin.opcua.config import OpcUaConfig, config_from_params
from drill_twin.opcua.endpoint import OpcUaEndpoint
from drill_twin.opcua.process import OpcUaProcess


def endpoint_for(config, guard, **kw):
    """OpcUaProcess (isolation process) or OpcUaEndpoint (thread) for the config; not started."""
    return (OpcUaProcess if config.isolation == "process" else OpcUaEndpoint)(config, guard, **kw)


__all__ = ["OpcUaConfig", "OpcUaEndpoint", "OpcUaProcess", "config_from_params", "endpoint_for"]
