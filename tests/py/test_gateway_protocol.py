"""aa-gateway's rotctld protocol from a plain socket client: the extended
response protocol ('+' and ';'), comma decimals, RPRT codes, bad input, and
the robustness rules (64 clients, 1 KiB lines, slow, half-closed and vanishing
clients) against aa-sim's firmware."""
import re
import socket
import time

from gateway_rig import read_until, wait_for

NUM = r"-?\d+\.\d\d"
# In position: the firmware settles within 0.01 deg, then holds the joint inside its
# 0.03 deg deadband with the drive off; plus get_pos's two decimals.
IN_POSITION_DEG = 0.03 + 0.005


def near(position, target):
    return all(abs(p - t) <= IN_POSITION_DEG for p, t in zip(position, target))


def settled(rig):
    """The position once it holds still (two readings 0.5 s apart)."""
    def still():
        a = rig.position()
        time.sleep(0.5)
        b = rig.position()
        return b if near(a, b) else None
    return wait_for(still, 20, "the mount to hold still")


def wait_no_clients(rig):
    wait_for(lambda: rig.metric("aa_rotctld_clients") == 0, 5, "the gateway to see its clients gone")


def ext_position(rig, prefix="+"):
    reply = rig.ask(f"{prefix}p\n", r"RPRT -?\d+\n$")
    sep = "\n" if prefix == "+" else prefix
    match = re.fullmatch(rf"get_pos:{re.escape(sep)}Azimuth: ({NUM}){re.escape(sep)}Elevation: ({NUM})"
                         rf"{re.escape(sep)}RPRT 0\n", reply)
    assert match, reply
    return float(match[1]), float(match[2])


def test_extended_protocol_drives_the_mount_as_rotctl_does(rig):
    # The rotctl sequence, in the extended response protocol: set_pos (10, 5),
    # get_pos until in position, stop, park, get_info, an out-of-range set_pos.
    assert rig.ask("+P 10 5\n", r"RPRT -?\d+\n$") == "set_pos: 10 5\nRPRT 0\n"
    wait_for(lambda: near(ext_position(rig), (10, 5)), 30, "+p within the in-position window of (10, 5)")
    assert near(ext_position(rig, ";"), (10, 5))
    assert rig.ask("+S\n", r"RPRT -?\d+\n$") == "stop:\nRPRT 0\n"
    assert rig.ask("+K\n", r"RPRT -?\d+\n$") == "park:\nRPRT 0\n"
    wait_for(lambda: near(ext_position(rig, ";"), (0, 0)), 30, ";p at the park position (0, 0)")
    assert re.fullmatch(r"get_info:\nInfo: aa-gateway[^\n]*\nRPRT 0\n", rig.ask("+_\n", r"RPRT -?\d+\n$"))
    assert rig.ask("+P 50 0\n", r"RPRT -?\d+\n$") == "set_pos: 50 0\nRPRT -1\n"


def test_extended_protocol_long_forms_and_separators(rig):
    assert re.fullmatch(rf"get_pos:\nAzimuth: {NUM}\nElevation: {NUM}\nRPRT 0\n",
                        rig.ask("+\\get_pos\n", r"RPRT -?\d+\n$"))
    assert re.fullmatch(rf"get_pos:\|Azimuth: {NUM}\|Elevation: {NUM}\|RPRT 0\n", rig.ask("|p\n", r"RPRT -?\d+\n$"))
    assert rig.ask(";\\set_pos 0 0\n", r"RPRT -?\d+\n$") == "set_pos: 0 0;RPRT 0\n"
    assert rig.ask(";\\stop\n", r"RPRT -?\d+\n$") == "stop:;RPRT 0\n"
    assert re.fullmatch(r"dump_state:\n1\n2\nmin_az=-44.000000\n(.*\n)*done\nRPRT 0\n",
                        rig.ask("+\\dump_state\n", r"RPRT -?\d+\n$"))


def test_rprt_codes_and_bad_input(rig):
    assert rig.ask("P 50 0\n") == "RPRT -1\n"            # beyond the soft limit: never sent
    assert rig.ask("P 1\n") == "RPRT -1\n"               # missing argument
    assert rig.ask("P nan 0\n") == "RPRT -1\n"
    assert rig.ask("M 3 50\n") == "RPRT -1\n"            # no such direction
    assert rig.ask("+P \x1b[2J 0\n", r"RPRT -?\d+\n$") == "set_pos: ?[2J 0\nRPRT -1\n"  # no control bytes echoed
    # Unknown commands get no bytes back, as from rotctld: the next reply is the next command's.
    assert re.fullmatch(rf"{NUM}\n{NUM}\n", rig.ask("xyz\n\\nonsense 1 2\n\np\n", r"\n.*\n$"))


def test_comma_decimals_as_gpredict_sends_them(rig):
    assert rig.ask("P 2,5 1,25\n") == "RPRT 0\n"
    wait_for(lambda: near(rig.position(), (2.5, 1.25)), 30, "the mount at (2.5, 1.25)")


def test_get_pos_answers_both_lines_in_one_segment(rig):
    # Gpredict reads the reply with a single recv(): both lines must come in one write.
    with rig.connect() as s:
        for _ in range(20):
            s.sendall(b"p\n")
            time.sleep(0.05)  # the reply is all there before we read
            assert re.fullmatch(rf"{NUM}\n{NUM}\n", s.recv(4096).decode())


def test_line_over_1_kib_is_refused_and_the_connection_goes_on(rig):
    with rig.connect() as s:
        s.sendall(b"P " + b"1" * 1100 + b" 0\np\n")
        reply = read_until(s, r"RPRT -8\n.*\n.*\n$")
        assert re.fullmatch(rf"RPRT -8\n{NUM}\n{NUM}\n", reply), reply
    assert rig.ask("p" + " " * 1022 + "\n", r"\n.*\n$").count("\n") == 2  # 1024 bytes: still a line


def test_64_concurrent_clients_and_the_65th_is_closed(rig):
    clients = [rig.connect() for _ in range(64)]
    try:
        # All 64 accepted first: on a loaded machine the gateway may not have
        # taken the last ones yet, and the 65th would then be a 64th.
        wait_for(lambda: rig.metric("aa_rotctld_clients") == 64, 20, "the gateway to accept 64 clients")
        with rig.connect() as extra:
            extra.settimeout(5)
            assert extra.recv(16) == b""  # closed at once rather than left hanging
        for s in clients:
            s.sendall(b"p\n")
        for s in clients:
            assert re.fullmatch(rf"{NUM}\n{NUM}\n", read_until(s, r"\n.*\n$"))
        assert rig.metric("aa_rotctld_clients") == 64
    finally:
        for s in clients:
            s.close()
        wait_no_clients(rig)


def rss_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        return int(next(line for line in f if line.startswith("VmRSS:")).split()[1])


def unsent_bytes(local_port, remote_port):
    """The send queue of this end of a loopback connection (/proc/net/tcp tx_queue)."""
    with open("/proc/net/tcp") as f:
        for line in f.readlines()[1:]:
            fields = line.split()
            local, remote = fields[1], fields[2]
            if int(local.split(":")[1], 16) == local_port and int(remote.split(":")[1], 16) == remote_port:
                return int(fields[4].split(":")[0], 16)
    raise AssertionError("connection not found")


def test_a_client_that_never_reads_is_not_read_and_does_not_block_the_others(rig):
    slow = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    slow.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # its replies fill up quickly
    slow.connect(("127.0.0.1", rig.rotctld_port))
    slow.setblocking(False)
    with slow:
        for _ in range(200):  # up to 6.4 MB of requests
            try:
                slow.send(b"p\n" * 16384)
            except BlockingIOError:
                time.sleep(0.05)
        # Its replies pile up unread, so the gateway stops reading it (it holds
        # at most 4 KiB of its requests and ~8 KiB of replies): what the client
        # sent stays queued in its own socket.
        # Nor does its memory grow meanwhile (measured while blocked: under ASan
        # freed memory stays resident in the quarantine, so growth from before
        # the flood would say nothing).
        time.sleep(0.5)
        port = slow.getsockname()[1]
        queued = unsent_bytes(port, rig.rotctld_port)
        rss = rss_kib(rig.gateway.pid)
        time.sleep(1.0)
        assert queued > 0 and unsent_bytes(port, rig.rotctld_port) == queued
        assert rss_kib(rig.gateway.pid) - rss < 256
        assert re.fullmatch(rf"{NUM}\n{NUM}\n", rig.ask("p\n", r"\n.*\n$"))  # the others are served
    wait_no_clients(rig)


def test_half_closed_client_gets_every_answer_then_is_closed(rig):
    with rig.connect() as s:
        s.sendall(b"P 1 1\np\n")
        s.shutdown(socket.SHUT_WR)
        reply = read_until(s, r"$^")  # until the gateway closes
        assert re.fullmatch(rf"RPRT 0\n{NUM}\n{NUM}\n", reply), reply
    with rig.connect() as s:
        # More than the line buffer and the output high-water mark hold at once.
        s.sendall(b"p\n" * 20000)
        s.shutdown(socket.SHUT_WR)
        reply = read_until(s, r"$^", timeout_s=20)
        assert reply.count("\n") == 40000 and re.fullmatch(rf"({NUM}\n{NUM}\n)+", reply), len(reply)


def test_client_vanishing_during_a_move_leaves_the_mount_stopped(rig):
    assert rig.ask("P 0 0\n") == "RPRT 0\n"
    wait_for(lambda: near(rig.position(), (0, 0)), 30, "the mount at (0, 0)")
    with rig.connect() as s:
        s.sendall(b"M 16 50\n")  # right: q1 towards its +44 deg soft limit
        assert read_until(s, r"\n$") == "RPRT 0\n"
        sent = rig.metric("aa_commands_sent_total")
        time.sleep(0.3)
    wait_no_clients(rig)
    assert rig.metric("aa_commands_sent_total") == sent + 1  # the gateway's STOP
    # It brakes to a halt far from the limit (unstopped, the jog ends at 44 deg) and stays there.
    q1, _ = settled(rig)
    assert 0 < q1 < 20
    time.sleep(1.0)
    assert abs(rig.position()[0] - q1) <= 0.05
