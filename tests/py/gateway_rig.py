"""aa-sim (--realtime, on a private loopback LCM URL) with aa-gateway beside it,
for the tests of the gateway with real clients (rotctl, Prometheus, sockets)."""
import os
import re
import socket
import subprocess
import time
import urllib.request

# A calm link: no slip, no rain, so no alignment starts while the tests point the mount.
CALM_SCENARIO = "[sim]\nduration_s = 900\n"


def free_port(kind=socket.SOCK_STREAM) -> int:
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(predicate, timeout_s, what):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")


class Rig:
    def __init__(self, tmp_path, scenario=CALM_SCENARIO, gateway_args=()):
        self.sim_path = os.environ["AA_SIM"]
        self.gateway_path = os.environ["AA_GATEWAY"]
        self.lcm_url = f"udpm://239.255.76.67:{free_port(socket.SOCK_DGRAM)}?ttl=0"
        self.rotctld_port = free_port()
        self.metrics_port = free_port()
        scenario_path = tmp_path / "calm.toml"
        scenario_path.write_text(scenario)
        self.sim_log = open(tmp_path / "aa-sim.log", "w")
        self.gateway_log = open(tmp_path / "aa-gateway.log", "w")
        self.sim = subprocess.Popen(
            [self.sim_path, str(scenario_path), "--realtime", "--lcm-url", self.lcm_url, "-q"],
            stdout=self.sim_log, stderr=subprocess.STDOUT)
        self.gateway = subprocess.Popen(
            [self.gateway_path, "--lcm-url", self.lcm_url,
             "--rotctld-listen", f"127.0.0.1:{self.rotctld_port}",
             "--metrics-listen", f"127.0.0.1:{self.metrics_port}", *gateway_args],
            stdout=self.gateway_log, stderr=subprocess.STDOUT)
        # Up once get_pos answers with numbers: the gateway hears the firmware.
        try:
            wait_for(lambda: re.match(r"-?\d+\.\d\d\n-?\d+\.\d\d\n$", self.ask("p\n")), 20,
                     "telemetry through aa-gateway")
        except AssertionError:
            self.close()
            raise

    def close(self):
        for p in (self.gateway, self.sim):
            p.terminate()
        for p in (self.gateway, self.sim):
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        self.sim_log.close()
        self.gateway_log.close()

    def connect(self) -> socket.socket:
        s = socket.create_connection(("127.0.0.1", self.rotctld_port), timeout=5)
        s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        return s

    def ask(self, text: str, expect_end=None) -> str:
        """Sends text on a fresh connection, returns the reply up to expect_end
        (a regex on the whole reply; default: up to the first newline-terminated reply)."""
        try:
            with self.connect() as s:
                s.sendall(text.encode())
                return read_until(s, expect_end or r"\n$")
        except OSError:
            return ""

    def rotctl(self, *args, timeout=20) -> subprocess.CompletedProcess:
        return subprocess.run(["rotctl", "-m", "2", "-r", f"127.0.0.1:{self.rotctld_port}", *args],
                              capture_output=True, text=True, timeout=timeout)

    def metrics_text(self) -> str:
        with urllib.request.urlopen(f"http://127.0.0.1:{self.metrics_port}/metrics", timeout=5) as r:
            assert r.status == 200
            assert r.headers["Content-Type"].startswith("text/plain; version=0.0.4")
            return r.read().decode()

    def metric(self, name_and_labels: str) -> float:
        for line in self.metrics_text().splitlines():
            if line.startswith(name_and_labels + " "):
                return float(line.split()[-1])
        raise AssertionError(f"{name_and_labels} not on the metrics page")

    def send_firmware_command(self, kind_name: str):
        """Publishes an aamsg.command_t on AA_COMMAND, as an LCM operator tool does."""
        import sys
        sys.path.insert(0, os.environ["AA_LCMGEN_DIR"])
        import lcm
        from aamsg import command_t
        message = command_t()
        message.seq = 7
        message.kind = getattr(command_t, kind_name)
        lcm.LCM(self.lcm_url).publish("AA_COMMAND", message.encode())

    def position(self):
        values = self.ask("p\n", r"\n.*\n$").split()
        return float(values[0]), float(values[1])


def read_until(sock, pattern, timeout_s=5.0) -> str:
    data = b""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        sock.settimeout(max(0.01, deadline - time.monotonic()))
        try:
            chunk = sock.recv(65536)
        except socket.timeout:
            break
        if not chunk:
            break
        data += chunk
        if re.search(pattern, data.decode(errors="replace"), re.S):
            break
    return data.decode(errors="replace")
