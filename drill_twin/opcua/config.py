"""Where and how the OPC UA endpoint listens: URL, security policies, certificates, who may connect.

Rules (checked before anything listens, ConfigError naming the parameter):
- the URL is opc.tcp://HOST:PORT; a host other than a loopback one (localhost, 127.x, ::1) needs
  opcua.allow_remote true;
- anonymous sessions only on a loopback endpoint (opcua.allow_anonymous, default true); a remote endpoint
  takes X509 user certificates listed in opcua.trusted_certificates and no anonymous session;
- a remote endpoint needs a security policy other than None, and every policy other than None needs the
  server's certificate and private key (opcua.certificate, opcua.private_key).
"""
from __future__ import annotations

import ipaddress
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlparse

from drill_twin.errors import ConfigError

POLICIES = ("None", "Basic256Sha256_Sign", "Basic256Sha256_SignAndEncrypt", "Aes128Sha256RsaOaep_Sign",
            "Aes128Sha256RsaOaep_SignAndEncrypt", "Aes256Sha256RsaPss_Sign", "Aes256Sha256RsaPss_SignAndEncrypt")
DEFAULT_URL = "opc.tcp://127.0.0.1:4840"
NAMESPACE_URI = "urn:drill_twin:twin"
ISOLATIONS = ("process", "thread")


@dataclass
class OpcUaConfig:
    url: str
    host: str
    port: int
    loopback: bool
    policies: list[str] = field(default_factory=lambda: ["None"])
    certificate: Path | None = None
    private_key: Path | None = None
    trusted_certificates: list[Path] = field(default_factory=list)
    allow_anonymous: bool = True       # effective: True only on a loopback endpoint
    update_period_s: float = 0.0       # least time between two output updates; 0: every frame
    isolation: str = "process"         # process: server in a child process; thread: in the node's process
    namespace: str = NAMESPACE_URI


def is_loopback(host: str) -> bool:
    if host.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _split(text: str) -> list[str]:
    return [t.strip() for t in str(text).split(",") if t.strip()]


def parse_config(url: str, *, allow_remote: bool = False, security_policies: str = "None", certificate: str = "",
                 private_key: str = "", trusted_certificates: str = "", allow_anonymous: bool = True,
                 update_period_s: float = 0.0, isolation: str = "process") -> OpcUaConfig:
    """Check the endpoint settings; ConfigError (opcua.<name>: problem) for anything that cannot be served."""
    u = urlparse(url.strip())
    if u.scheme != "opc.tcp" or not u.hostname:
        raise ConfigError("opcua.url", f"{url!r}: expected opc.tcp://HOST:PORT (e.g. {DEFAULT_URL})")
    try:
        port = u.port or 4840
    except ValueError:
        raise ConfigError("opcua.url", f"{url!r}: the port is not a number in 1..65535") from None
    host = u.hostname
    loopback = is_loopback(host)
    if not loopback and not allow_remote:
        raise ConfigError("opcua.url", f"{url!r} serves beyond this machine: set opcua.allow_remote true (and a "
                                       f"security policy, certificates and trusted client certificates), or use "
                                       f"127.0.0.1")
    policies = _split(security_policies) or ["None"]
    for p in policies:
        if p not in POLICIES:
            raise ConfigError("opcua.security_policies", f"{p!r} is not one of {', '.join(POLICIES)}")
    if not loopback and "None" in policies:
        raise ConfigError("opcua.security_policies", "a remote endpoint needs signed or encrypted messages: "
                                                     "drop None (e.g. Basic256Sha256_SignAndEncrypt)")
    cert = Path(certificate).expanduser() if certificate else None
    key = Path(private_key).expanduser() if private_key else None
    if any(p != "None" for p in policies):
        for name, path in (("opcua.certificate", cert), ("opcua.private_key", key)):
            if path is None:
                raise ConfigError(name, f"security policy {[p for p in policies if p != 'None'][0]} needs the "
                                        f"server's certificate and private key (PEM or DER files)")
            if not path.is_file():
                raise ConfigError(name, f"{path}: no such file")
    trusted = [Path(t).expanduser() for t in _split(trusted_certificates)]
    for t in trusted:
        if not t.is_file():
            raise ConfigError("opcua.trusted_certificates", f"{t}: no such file")
    if not loopback and not trusted:
        raise ConfigError("opcua.trusted_certificates", "a remote endpoint admits no anonymous session: list "
                                                        "the client certificates allowed to connect")
    if isolation not in ISOLATIONS:
        raise ConfigError("opcua.isolation", f"{isolation!r} is not one of {', '.join(ISOLATIONS)}")
    if not update_period_s >= 0:
        raise ConfigError("opcua.update_period_s", f"{update_period_s!r}: must be >= 0")
    return OpcUaConfig(url=f"opc.tcp://{host if ':' not in host else f'[{host}]'}:{port}", host=host, port=port,
                       loopback=loopback, policies=policies, certificate=cert, private_key=key,
                       trusted_certificates=trusted, allow_anonymous=bool(allow_anonymous) and loopback,
                       update_period_s=float(update_period_s), isolation=isolation)


def config_from_params(p: dict) -> OpcUaConfig:
    """From the node's parameters (opcua.*)."""
    return parse_config(p["opcua.url"], allow_remote=p["opcua.allow_remote"],
                        security_policies=p["opcua.security_policies"], certificate=p["opcua.certificate"],
                        private_key=p["opcua.private_key"], trusted_certificates=p["opcua.trusted_certificates"],
                        allow_anonymous=p["opcua.allow_anonymous"], update_period_s=p["opcua.update_period_s"],
                        isolation=p["opcua.isolation"])
