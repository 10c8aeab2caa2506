"""aa-gateway's metrics with the real Prometheus tools: `promtool check metrics`
on the page, and a Prometheus 2.42 server on loopback scraping it, queried
through its HTTP API for the received level and the UAS counter."""
import json
import subprocess
import urllib.parse
import urllib.request

from gateway_rig import free_port, wait_for


def test_promtool_check_metrics_is_clean(rig):
    # Wait for a second of link quality, so the G.826 families have samples too.
    wait_for(lambda: "aa_error_performance_uas_seconds_total " in rig.metrics_text(), 10, "AA_LINK_QUALITY")
    page = rig.metrics_text()
    result = subprocess.run(["promtool", "check", "metrics"], input=page, capture_output=True, text=True, timeout=30)
    assert result.returncode == 0 and result.stdout == "" and result.stderr == "", result.stdout + result.stderr
    for name in ("aa_actual_received_level_dbm", "aa_received_level_alarm_threshold_dbm",
                 "aa_error_performance_es_seconds_total", "aa_error_performance_interval_es_seconds",
                 "aa_realignments_total", "aa_relay_operations_total", "aa_faults_total", "aa_commands_dropped_total",
                 "aa_alignment_mode", "aa_joint_angle_degrees", "aa_relay_driver_axis"):
        assert f"\n# TYPE {name} " in page, name


def test_the_metrics_server_answers_only_metrics(rig):
    for path, status in (("/", 404), ("/metrics/x", 404)):
        try:
            urllib.request.urlopen(f"http://127.0.0.1:{rig.metrics_port}{path}", timeout=5)
            raise AssertionError(f"{path} answered 200")
        except urllib.error.HTTPError as e:
            assert e.code == status


def query(port, expression):
    url = f"http://127.0.0.1:{port}/api/v1/query?" + urllib.parse.urlencode({"query": expression})
    try:
        with urllib.request.urlopen(url, timeout=5) as r:
            answer = json.load(r)
    except OSError:
        return None
    assert answer["status"] == "success", answer
    return answer["data"]["result"]


def test_prometheus_scrapes_the_received_level_and_uas(rig, tmp_path):
    port = free_port()
    config = tmp_path / "prometheus.yml"
    config.write_text(
        "global:\n  scrape_interval: 1s\n  scrape_timeout: 1s\n"
        "scrape_configs:\n  - job_name: aa\n    static_configs:\n"
        f"      - targets: ['127.0.0.1:{rig.metrics_port}']\n")
    with open(tmp_path / "prometheus.log", "w") as log:
        server = subprocess.Popen(
            ["prometheus", f"--config.file={config}", f"--storage.tsdb.path={tmp_path / 'tsdb'}",
             f"--web.listen-address=127.0.0.1:{port}"], stdout=log, stderr=subprocess.STDOUT)
        try:
            level = wait_for(lambda: query(port, 'aa_actual_received_level_dbm{source="firmware"}'), 60,
                             "Prometheus to scrape aa_actual_received_level_dbm")
            assert -110 < float(level[0]["value"][1]) < -10
            truth = wait_for(lambda: query(port, 'aa_actual_received_level_dbm{source="simulator_truth"}'), 30,
                             "the simulator's true level")
            assert -110 < float(truth[0]["value"][1]) < -10
            uas = wait_for(lambda: query(port, "aa_error_performance_uas_seconds_total"), 30, "the UAS counter")
            assert float(uas[0]["value"][1]) >= 0
            assert uas[0]["metric"]["job"] == "aa"
        finally:
            server.terminate()
            server.wait(timeout=30)
