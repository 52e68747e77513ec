"""A small system under test on MQTT for the SUT-judged campaign: it follows the health hilgate publishes for
one parameter (mosquitto_sub on <prefix>/<bench>/<parameter>/health) and, DELAY seconds after it reads
FAILED, publishes 1 on its own alarm topic (mosquitto_pub, not retained); 0 when the parameter is OK again.

Usage: sut_mqtt.py PORT HEALTH_TOPIC ALARM_TOPIC DELAY_S"""
import json
import subprocess
import sys
import time

PORT, HEALTH, ALARM, DELAY = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
sub = subprocess.Popen(["mosquitto_sub", "-h", "127.0.0.1", "-p", PORT, "-t", HEALTH], stdout=subprocess.PIPE,
                       text=True, bufsize=1)
alarmed = False
for line in sub.stdout:
    failed = json.loads(line)["health"] == "FAILED"
    if failed != alarmed:
        if failed:
            time.sleep(DELAY)
        subprocess.run(["mosquitto_pub", "-h", "127.0.0.1", "-p", PORT, "-t", ALARM, "-m", "1" if failed else "0"],
                       check=True)
        alarmed = failed
