"""The demo bench (examples/demo.toml) moved into a temporary directory, with free ports, so a test can run it
beside other tests; `bench_keys` are added to its [bench] table."""
import os

from testlib import free_port


def write_demo_bench(d, bench_keys=""):
    text = open(os.path.join(os.environ["HILGATE_SOURCE_DIR"], "examples/demo.toml")).read()
    text = text.replace("/tmp/hilgate-demo", d).replace("port = 15020", "port = 0")
    text = text.replace("port = 15021", f"port = {free_port()}")
    text = text.replace("[bench]\n", "[bench]\n" + bench_keys, 1)
    path = os.path.join(d, "bench.toml")
    with open(path, "w") as f:
        f.write(text)
    return path
