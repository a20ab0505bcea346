"""OPC UA endpoint, checked with an independent asyncua client.

Part 1, the endpoint alone (a real InputGuard, no twin): engineering units are UN/CEFACT EUInformation
with the UnitIds the OPC Foundation's table gives (r/min 5394509, from Eclipse Milo's copy of it), setpoint
writes follow the guard's rules with OPC UA status codes, the endpoint settings refuse what must not be
served, and a SignAndEncrypt endpoint with X509 user certificates admits a trusted client only.

Part 2, the node as its own process with --opcua: a client browses Twin / Outputs / Setpoints /
Diagnostics, subscribes to bit RPM at 10 Hz (notifications arrive and equal the DDS DrillState of the same
simulation time), writes the motor voltage and sees bit RPM respond, and an out-of-limit write is refused
with BadOutOfRange and counted on /diagnostics and in Twin/Diagnostics.
"""
from __future__ import annotations

import asyncio
import os
import random
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

asyncua = pytest.importorskip("asyncua")
from asyncua import Client, ua  # noqa: E402

from drill_twin.bench.node_process import restore_domain, stop_node, use_domain  # noqa: E402
from drill_twin.errors import ConfigError  # noqa: E402
from drill_twin.opcua.config import parse_config  # noqa: E402
from drill_twin.opcua.endpoint import OUTPUTS, OpcUaEndpoint, source_time  # noqa: E402
from drill_twin.opcua.eu import unit_id  # noqa: E402
from drill_twin.ros.input_guard import InputGuard  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
SCENE = Path(__file__).parent / "ros_procs" / "short_scene.yaml"
NS = "urn:drill_twin:twin"
LIMITS = {"hook_velocity": (-2.0, 2.0), "motor_voltage": (-1000.0, 1000.0), "rpm": (-300.0, 300.0)}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unit_ids_are_the_published_un_cefact_ones():
    # OPC UA Part 8 5.6.3 / UNECE_to_OPCUA.csv, as in Eclipse Milo's CefactEngineeringUnits
    assert unit_id("RPM") == 5394509 and unit_id("M44") == 5059636 and unit_id("C81") == 4405297
    assert unit_id("NU") == (ord("N") << 8) | ord("U")


@pytest.mark.parametrize("kw, key, text", [
    ({"url": "http://127.0.0.1:4840"}, "opcua.url", "expected opc.tcp://HOST:PORT"),
    ({"url": "opc.tcp://0.0.0.0:4840"}, "opcua.url", "set opcua.allow_remote true"),
    ({"url": "opc.tcp://10.1.2.3:4840", "allow_remote": True}, "opcua.security_policies", "drop None"),
    ({"url": "opc.tcp://10.1.2.3:4840", "allow_remote": True, "security_policies": "Basic256Sha256_Sign"},
     "opcua.certificate", "needs the server's certificate"),
    ({"url": "opc.tcp://127.0.0.1:4840", "security_policies": "Rot13"}, "opcua.security_policies", "not one of"),
])
def test_endpoint_settings_refuse_what_must_not_be_served(kw, key, text):
    url = kw.pop("url")
    with pytest.raises(ConfigError) as err:
        parse_config(url, **kw)
    assert err.value.key == key and text in str(err.value) and "\n" not in str(err.value)


def test_anonymous_only_on_localhost(tmp_path):
    assert parse_config("opc.tcp://localhost:4840").allow_anonymous
    cert = tmp_path / "c.der"
    cert.write_bytes(b"x")
    remote = parse_config("opc.tcp://10.1.2.3:4840", allow_remote=True, allow_anonymous=True,
                          security_policies="Basic256Sha256_SignAndEncrypt", certificate=str(cert),
                          private_key=str(cert), trusted_certificates=str(cert))
    assert not remote.allow_anonymous and remote.trusted_certificates == [cert]


async def _connect(url, **security):
    c = Client(url, timeout=10)
    if security:
        c.application_uri = "urn:drill_twin:test-client"
        await c.set_security_string(security["string"])
        if "user_cert" in security:
            await c.load_client_certificate(security["user_cert"])
            await c.load_private_key(security["user_key"])
    await c.connect()
    return c


def test_setpoint_writes_follow_the_input_guard(tmp_path):
    port = free_port()
    guard = InputGuard(LIMITS, limit_action="reject")
    ep = OpcUaEndpoint(parse_config(f"opc.tcp://127.0.0.1:{port}"), guard,
                       initial_setpoints={"motor_voltage": 0.0, "hook_velocity": 0.0, "rpm": 80.0})
    ep.start()

    async def scenario():
        c = await _connect(f"opc.tcp://127.0.0.1:{port}")
        try:
            ns = await c.get_namespace_index(NS)
            mv = c.get_node(ua.NodeId("Twin.Setpoints.MotorVoltage", ns))
            await mv.write_value(ua.Variant(400.0, ua.VariantType.Double))
            for bad in (5000.0, float("nan"), float("inf")):
                with pytest.raises(ua.UaStatusCodeError) as err:
                    await mv.write_value(ua.Variant(bad, ua.VariantType.Double))
                assert err.value.code == ua.StatusCodes.BadOutOfRange
            with pytest.raises(ua.UaStatusCodeError) as err:              # a Double variable
                await mv.write_value(ua.Variant(400, ua.VariantType.Int32))
            assert err.value.code == ua.StatusCodes.BadTypeMismatch
            assert await mv.read_value() == 400.0                         # the last good value stays
            out = c.get_node(ua.NodeId("Twin.Outputs.BitRPM", ns))
            dv = await out.read_data_value(raise_on_bad_status=False)        # nothing published yet
            assert dv.StatusCode.value == ua.StatusCodes.BadWaitingForInitialData
            with pytest.raises(ua.UaStatusCodeError):                     # outputs are read-only
                await out.write_value(ua.Variant(1.0, ua.VariantType.Double))
            rejected = c.get_node(ua.NodeId("Twin.Diagnostics.OpcUaWritesRejected", ns))
            assert await rejected.read_value() == 4
        finally:
            await c.disconnect()

    try:
        asyncio.run(scenario())
        taken = ep.take_setpoints()
        # what the node's guard gets: the good value and the three bad ones (it counts those as rejected)
        assert taken[0] == ("motor_voltage", 400.0) and len(taken) == 4
        for ch, v in taken:
            guard.offer(ch, v, 0.0)
        totals = guard.totals()
        assert totals["accepted"] == 1 and totals["rejected_out_of_limits"] == 1 and totals["rejected_nan"] == 1 \
            and totals["rejected_inf"] == 1
    finally:
        ep.stop()


def test_clamping_guard_answers_good_clamped():
    port = free_port()
    guard = InputGuard(LIMITS, limit_action="clamp")
    ep = OpcUaEndpoint(parse_config(f"opc.tcp://127.0.0.1:{port}"), guard)
    ep.start()

    async def scenario():
        c = await _connect(f"opc.tcp://127.0.0.1:{port}")
        try:
            ns = await c.get_namespace_index(NS)
            hv = c.get_node(ua.NodeId("Twin.Setpoints.HookVelocity", ns))
            res = await c.uaclient.write_attributes([hv.nodeid], [ua.DataValue(ua.Variant(9.0, ua.VariantType.Double))],
                                                     ua.AttributeIds.Value)
            assert res[0].value == ua.StatusCodes.GoodClamped
            assert await hv.read_value() == 2.0
        finally:
            await c.disconnect()

    try:
        asyncio.run(scenario())
        assert ep.take_setpoints() == [("hook_velocity", 9.0)]   # the guard clamps it again, and counts it
    finally:
        ep.stop()


def test_sign_and_encrypt_endpoint_admits_trusted_client_certificates_only(tmp_path):
    from asyncua.crypto.cert_gen import setup_self_signed_certificate
    from cryptography.x509.oid import ExtendedKeyUsageOID

    async def make(name, uri, use):
        key, cert = tmp_path / f"{name}.pem", tmp_path / f"{name}.der"
        await setup_self_signed_certificate(key, cert, uri, "localhost", [use], {"commonName": name})
        return key, cert

    skey, scert = asyncio.run(make("server", "urn:drill_twin:server", ExtendedKeyUsageOID.SERVER_AUTH))
    ckey, ccert = asyncio.run(make("client", "urn:drill_twin:test-client", ExtendedKeyUsageOID.CLIENT_AUTH))
    okey, ocert = asyncio.run(make("other", "urn:drill_twin:test-client", ExtendedKeyUsageOID.CLIENT_AUTH))
    port = free_port()
    cfg = parse_config(f"opc.tcp://127.0.0.1:{port}", security_policies="Basic256Sha256_SignAndEncrypt",
                       certificate=str(scert), private_key=str(skey), trusted_certificates=str(ccert),
                       allow_anonymous=False)
    ep = OpcUaEndpoint(cfg, InputGuard(LIMITS))
    ep.start()
    url = f"opc.tcp://127.0.0.1:{port}"

    async def scenario():
        endpoints = await Client(url).connect_and_get_server_endpoints()
        assert {e.SecurityPolicyUri.rsplit("#", 1)[-1] for e in endpoints} == {"Basic256Sha256"}
        tokens = {t.TokenType for e in endpoints for t in e.UserIdentityTokens}
        assert tokens == {ua.UserTokenType.Certificate}                  # no anonymous, no password
        good = f"Basic256Sha256,SignAndEncrypt,{ccert},{ckey},{scert}"
        c = await _connect(url, string=good, user_cert=str(ccert), user_key=str(ckey))
        try:
            ns = await c.get_namespace_index(NS)
            assert await c.get_node(ua.NodeId("Twin.Setpoints.RPM", ns)).read_value() == 0.0
        finally:
            await c.disconnect()
        with pytest.raises(Exception):                                   # not a trusted certificate
            c2 = await _connect(url, string=f"Basic256Sha256,SignAndEncrypt,{ocert},{okey},{scert}",
                                user_cert=str(ocert), user_key=str(okey))
            await c2.disconnect()
        with pytest.raises(Exception):                                   # no security at all
            c3 = await _connect(url)
            await c3.disconnect()

    try:
        asyncio.run(scenario())
    finally:
        ep.stop()


def test_a_port_in_use_is_a_one_line_config_error():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        ep = OpcUaEndpoint(parse_config(f"opc.tcp://127.0.0.1:{port}"), InputGuard(LIMITS))
        with pytest.raises(ConfigError) as err:
            ep.start()
        assert err.value.key == "opcua.url" and "cannot serve" in str(err.value) and "\n" not in str(err.value)


# -- part 2: the node with --opcua, a DDS listener and an OPC UA client ------------------------------------
@pytest.fixture(scope="module")
def node_run(tmp_path_factory):
    from drill_twin.ros import rclpy_compat as rclpy
    from drill_twin.ros.rclpy_compat.msgs.diagnostic_msgs import DiagnosticArray
    from drill_twin.ros.rclpy_compat.msgs.drill_twin_msgs import DrillState
    from drill_twin.ros.rclpy_compat.node import Node
    from drill_twin.ros.rclpy_compat.qos import QoSProfile

    tmp = tmp_path_factory.mktemp("opcua_node")
    domain = random.Random(os.getpid() ^ time.time_ns()).choice([*range(1, 100), *range(200, 233)])
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    for var in ("CYCLONEDDS_URI", "ROS_STATIC_PEERS", "ROS_LOCALHOST_ONLY"):
        env.pop(var, None)
    port = free_port()
    url = f"opc.tcp://127.0.0.1:{port}"
    log = open(tmp / "node.out", "w")
    proc = subprocess.Popen([sys.executable, "-m", "drill_twin.cli.main", "node", "--scene", str(SCENE),
                             "--opcua", url, "--ros-args", "-p", "setpoint_timeout_s:=0.0",
                             "-p", "diagnostics_period_s:=0.5"],
                            env=env, cwd=str(REPO), stdout=log, stderr=subprocess.STDOUT)
    old = use_domain(domain)
    rclpy.init(args=["opcua_test"])
    node = Node("opcua_test_listener")
    got = {"state": [], "diagnostics": []}
    qos = QoSProfile(depth=1000)
    node.create_subscription(DrillState, "/drill_twin/state", lambda m: got["state"].append(m), qos)
    node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: got["diagnostics"].append(m), qos)
    ex = rclpy.executors.SingleThreadedExecutor()
    ex.add_node(node)
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            ex.spin_once(timeout_sec=0.02)

    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    result = {"url": url, "got": got, "proc": proc, "log": tmp / "node.out"}
    try:
        result["client"] = asyncio.run(_node_scenario(url, proc, tmp / "node.out"))
        time.sleep(0.3)
    finally:
        result["rc"] = stop_node(proc, 20)
        stop.set()
        spinner.join(2)
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown()
        restore_domain(old)
    return result


async def _node_scenario(url, proc, log_path):
    c = None
    t0 = time.monotonic()
    while c is None:
        assert proc.poll() is None, f"the node exited: {log_path.read_text()[-2000:]}"
        assert time.monotonic() - t0 < 120, f"no OPC UA endpoint: {log_path.read_text()[-2000:]}"
        try:
            c = await _connect(url)
        except (OSError, asyncio.TimeoutError, ua.UaError):
            await asyncio.sleep(0.3)
    r = {"browse": {}, "notes": []}
    try:
        ns = await c.get_namespace_index(NS)
        twin = await c.nodes.objects.get_child([f"{ns}:Twin"])
        for folder in await twin.get_children():
            name = (await folder.read_browse_name()).Name
            r["browse"][name] = [(await n.read_browse_name()).Name for n in await folder.get_children()]
        bit = await twin.get_child([f"{ns}:Outputs", f"{ns}:BitRPM"])
        r["bit_eu"] = await (await bit.get_child(["0:EngineeringUnits"])).read_value()
        mv = await twin.get_child([f"{ns}:Setpoints", f"{ns}:MotorVoltage"])
        r["mv_range"] = await (await mv.get_child(["0:EURange"])).read_value()
        r["mv_access"] = await mv.read_attribute(ua.AttributeIds.UserAccessLevel)

        class Handler:
            def datachange_notification(self, node, val, data):
                dv = data.monitored_item.Value
                if dv.StatusCode is None or dv.StatusCode.is_good():   # before the first frame: Bad, no stamp
                    r["notes"].append((time.monotonic(), val, dv.SourceTimestamp))
                else:
                    r["waiting"] = r.get("waiting", 0) + 1

        sub = await c.create_subscription(100, Handler())                 # 10 Hz
        await sub.subscribe_data_change(bit, queuesize=1, sampling_interval=100)
        await asyncio.sleep(2.5)
        r["t_write"] = time.monotonic()
        await mv.write_value(ua.Variant(600.0, ua.VariantType.Double))
        await asyncio.sleep(1.6)
        try:
            await mv.write_value(ua.Variant(5000.0, ua.VariantType.Double))
            r["bad_write"] = "accepted"
        except ua.UaStatusCodeError as exc:
            r["bad_write"] = exc.code
        await asyncio.sleep(1.2)
        r["mv_after"] = await mv.read_value()
        diag = await twin.get_child([f"{ns}:Diagnostics"])
        r["diag"] = {(await n.read_browse_name()).Name: await n.read_value() for n in await diag.get_children()}
        await sub.delete()
    finally:
        await c.disconnect()
    return r


def test_address_space_is_browsable_with_units_and_limits(node_run):
    b = node_run["client"]["browse"]
    assert set(b) == {"Outputs", "Setpoints", "Diagnostics"}
    assert {name for name, *_ in OUTPUTS} | {"OnBottom", "StickSlip"} == set(b["Outputs"])
    assert b["Setpoints"] == ["HookVelocity", "MotorVoltage", "RPM"]
    assert {"RealTimeFactor", "LatenessP99", "SetpointsRejected", "OpcUaWritesRejected"} <= set(b["Diagnostics"])
    eu = node_run["client"]["bit_eu"]
    assert eu.NamespaceUri == "http://www.opcfoundation.org/UA/units/un/cefact" and eu.UnitId == 5394509
    rng = node_run["client"]["mv_range"]
    assert (rng.Low, rng.High) == (-1000.0, 1000.0)                          # the node's default limits
    assert node_run["client"]["mv_access"].Value.Value & ua.AccessLevel.CurrentWrite.mask


def test_bit_rpm_notifications_at_10_hz_equal_the_dds_state(node_run):
    notes = [n for n in node_run["client"]["notes"] if n[0] < node_run["client"]["t_write"]]
    t = np.array([n[0] for n in notes])
    assert len(notes) >= 12, len(notes)                                    # 2.5 s at 10 Hz
    assert 0.07 < float(np.median(np.diff(t))) < 0.15
    dds = {}
    for m in node_run["got"]["state"]:
        dds[m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec] = m.bit_rpm
    matched = 0
    for _, value, src in node_run["client"]["notes"]:
        stamp = round((src - source_time(0)).total_seconds() * 1e9)
        if stamp in dds:
            assert value == dds[stamp], (stamp, value, dds[stamp])          # the same float, not a near one
            matched += 1
    assert matched >= 0.9 * len(node_run["client"]["notes"]), (matched, len(node_run["client"]["notes"]))


def test_motor_voltage_write_moves_bit_rpm(node_run):
    c = node_run["client"]
    tw = c["t_write"]
    before = [v for t, v, _ in c["notes"] if tw - 1.5 <= t < tw]
    after = [v for t, v, _ in c["notes"] if tw + 0.6 <= t < tw + 1.5]
    assert len(before) >= 8 and len(after) >= 6
    assert np.mean(after) > np.mean(before) + 15.0, (np.mean(before), np.mean(after))   # 600 V: faster


def test_out_of_limit_write_is_refused_and_counted(node_run):
    c = node_run["client"]
    assert c["bad_write"] == ua.StatusCodes.BadOutOfRange
    assert c["mv_after"] == 600.0                                           # the last good setpoint holds
    assert c["diag"]["OpcUaWritesRejected"] == 1 and c["diag"]["OpcUaWritesAccepted"] == 1
    assert c["diag"]["SetpointsRejected"] >= 1 and c["diag"]["SolverFailures"] == 0
    last = node_run["got"]["diagnostics"][-1]
    (inputs,) = [s for s in last.status if s.name == "drill_twin: inputs"]
    values = {kv.key: kv.value for kv in inputs.values}
    assert values["motor_voltage.rejected_out_of_limits"] == "1" and values["motor_voltage.last_rejected"] == "5000"
    assert node_run["rc"] == 0, node_run["log"].read_text()[-2000:]
