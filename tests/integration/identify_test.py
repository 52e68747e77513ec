"""hilgate identify end to end: parameters drawn at random (seed printed; IDENTIFY_SEED repeats a draw) are
recovered from `hilgate simulate` runs on truths made here (steps, a ramp, a long still segment); the Allan
deviation matches an independent numpy estimator written from the IEEE definition to 1e-9; grading names the
parameter out of the seed's range; the emitted model's sigma is honest against the data it came from; bad inputs exit 2 with a message, and no JSON ever holds a NaN."""
import json
import os
import random
import sqlite3
import subprocess
import sys
import tempfile

import numpy as np

HILGATE = os.environ["HILGATE"]
SEED = int(os.environ.get("IDENTIFY_SEED", "16"))
rng = random.Random(SEED)
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(*args):
    return subprocess.run([HILGATE, *args], capture_output=True, text=True, timeout=240)


def strict_json(text):
    def no_nan(name):
        raise ValueError("non-finite number in the JSON: " + name)
    return json.loads(text, parse_constant=no_nan)


def write_truth(path, duration_s, rate_hz):
    # Steps between levels every 6 s, a ramp, then a long still segment.
    with open(path, "w") as f:
        f.write("t_s,latitude_deg,longitude_deg,height_m\n")
        for k in range(int(duration_s * rate_hz) + 1):
            t = k / rate_hz
            if t < 0.5 * duration_s:
                h = 1000 + 150 * ((int(t / 6) * 7) % 5)
            elif t < 0.6 * duration_s:
                h = 1000 + 3.0 * (t - 0.5 * duration_s)
            else:
                h = 1000 + 3.0 * 0.1 * duration_s
            f.write(f"{t:.4f},50.4,30.5,{h:.3f}\n")


def identify(csv, sensor, config, *extra):
    r = run("identify", csv, "--sensor", sensor, "--config", config, "--json", *extra)
    check(r.returncode in (0, 1), f"identify {sensor} runs (rc {r.returncode}) {r.stderr.strip()}")
    return r.returncode, strict_json(r.stdout)["outputs"][0] if r.stdout else None


def estimate(out, section, name):
    return out[section][name]["value"]


def air_data_recovery(tmp):
    omega, zeta = rng.uniform(10.5, 14.5), rng.uniform(0.7, 0.8)
    print(f"seed {SEED}: air data omega {omega:.3f} zeta {zeta:.3f}")
    write_truth(f"{tmp}/adc-truth.csv", 300, 100)
    with open(f"{tmp}/adc.toml", "w") as f:
        f.write(f'[truth]\nsource = "csv"\nfile = "adc-truth.csv"\n[[sensor]]\nname = "adc"\ntype = "air_data"\n'
                f"altitude_omega_radps = {omega}\naltitude_zeta = {zeta}\naltitude_noise_sigma_m = 1.0\n")
    r = run("simulate", f"{tmp}/adc.toml", "--duration", "300", "--rate", "100", "--out", f"{tmp}/adc.csv", "--quiet")
    check(r.returncode == 0, "simulate air data " + r.stderr.strip())
    rc, out = identify(f"{tmp}/adc.csv", "adc", f"{tmp}/adc.toml", "--output", "pressure_altitude_m",
                       "--report", f"{tmp}/adc.html")
    got_omega, got_zeta = estimate(out, "dynamics", "omega_radps"), estimate(out, "dynamics", "zeta")
    check(abs(got_omega / omega - 1) < 0.03, f"omega {got_omega:.3f} within 3 % of {omega:.3f}")
    check(abs(got_zeta / zeta - 1) < 0.03, f"zeta {got_zeta:.4f} within 3 % of {zeta:.4f}")
    check(rc == 0 and all(g["verdict"] != "FAIL" for g in out["grade"]), "inside the seed's range: no FAIL")
    html = open(f"{tmp}/adc.html").read()
    check(html.count("<svg") >= 3 and "Allan deviation" in html and "Step response" in html, "--report has the plots")


def baro_recovery(tmp):
    t_c, gm_sigma, gm_tau = rng.uniform(0.2, 1.0), rng.uniform(1.5, 3.0), rng.uniform(30, 50)
    bias = rng.uniform(-20, 20)
    duration = round(100 * gm_tau)
    print(f"seed {SEED}: baro T {t_c:.3f} GM sigma {gm_sigma:.3f} tau {gm_tau:.2f} bias {bias:.3f}")
    write_truth(f"{tmp}/baro-truth.csv", duration, 20)
    with open(f"{tmp}/baro.toml", "w") as f:
        f.write(f'[truth]\nsource = "csv"\nfile = "baro-truth.csv"\n[[sensor]]\nname = "baro"\n'
                f'type = "baro_altimeter"\ntime_constant_s = {t_c}\ntime_constant_pressure_exponent = 0\n'
                f"bias_sigma_m = 0\nsigma_h0_m = 0.5\nsigma_a_m_per_km = 0\nsigma_b_m_per_km2 = 0\n"
                f"markov_sigma_m = {gm_sigma}\nmarkov_tau_s = {gm_tau}\n"
                f'[[fault]]\ntarget = "baro.altitude_m"\ntype = "bias"\nvalue = {bias}\n')
    r = run("simulate", f"{tmp}/baro.toml", "--duration", str(duration), "--rate", "20", "--out",
            f"{tmp}/baro.csv", "--quiet")
    check(r.returncode == 0, "simulate baro " + r.stderr.strip())
    _, out = identify(f"{tmp}/baro.csv", "baro", f"{tmp}/baro.toml", "--out", f"{tmp}/baro-identified.toml")
    got_t = estimate(out, "dynamics", "time_constant_s")
    check(abs(got_t / t_c - 1) < 0.03, f"T {got_t:.4f} within 3 % of {t_c:.4f}")
    gm = out["errors"]["gauss_markov"]
    check(gm is not None, "a Gauss-Markov error is found")
    if gm:
        check(abs(gm["sigma"]["value"] / gm_sigma - 1) < 0.15, f"GM sigma {gm['sigma']['value']:.3f} within 15 %")
        check(abs(gm["tau_s"]["value"] / gm_tau - 1) < 0.25, f"GM tau {gm['tau_s']['value']:.2f} within 25 %")
    b = out["errors"]["bias"]
    # Three standard errors: a one-SE bound fails one honest run in three by definition.
    check(abs(b["value"] - bias) < 3 * b["std_error"], f"bias {b['value']:.3f} +- {b['std_error']:.3f} vs {bias:.3f}")
    model = open(f"{tmp}/baro-identified.toml").read()
    check("markov_tau_s" in model and "time_constant_s" in model, "--out writes the bench's keys")


def grading_fails_outside_the_seed(tmp):
    with open(f"{tmp}/fast.toml", "w") as f:
        f.write('[truth]\nsource = "csv"\nfile = "adc-truth.csv"\n[[sensor]]\nname = "adc"\ntype = "air_data"\n'
                "altitude_omega_radps = 20\naltitude_zeta = 0.75\n")
    run("simulate", f"{tmp}/fast.toml", "--duration", "300", "--rate", "100", "--out", f"{tmp}/fast.csv", "--quiet")
    rc, out = identify(f"{tmp}/fast.csv", "adc", f"{tmp}/fast.toml", "--output", "pressure_altitude_m")
    failed = [g["parameter"] for g in out["grade"] if g["verdict"] == "FAIL"]
    check(rc == 1 and failed == ["altitude_omega_radps"], f"omega 20 fails the seed's range, naming it: {failed}")


def adev_reference(y, tau0, m):
    # IEEE 1139 / 952 overlapping estimator, from the phase x_k = tau0 * sum y.
    x = np.concatenate(([0.0], np.cumsum((y - y.mean()) * tau0)))
    n = len(x)
    d = x[2 * m:] - 2 * x[m:n - m] + x[:n - 2 * m]
    return np.sqrt(np.sum(d * d) / (2.0 * (m * tau0) ** 2 * (n - 2 * m)))


def adev_matches_numpy(tmp):
    gen = np.random.default_rng(SEED)
    count, tau0 = 50000, 0.02
    y = gen.normal(0, 0.5, count) + np.cumsum(gen.normal(0, 0.01, count)) + 40.0
    with open(f"{tmp}/plain.csv", "w") as f:
        f.write("t_s,value,truth\n")
        for k in range(count):
            f.write(f"{k * tau0:.4f},{y[k]!r},0\n")
    r = run("identify", f"{tmp}/plain.csv", "--sensor", "unit", "--raw", "--json")
    check(r.returncode == 0, "identify a plain CSV " + r.stderr.strip())
    allan = strict_json(r.stdout)["outputs"][0]["allan"]
    worst, wrong_n = 0.0, []
    for tau, adev, n in zip(allan["tau_s"], allan["adev"], allan["n"]):
        m = round(tau / tau0)
        worst = max(worst, abs(adev / adev_reference(y, tau0, m) - 1))
        if n != count + 1 - 2 * m:
            wrong_n.append(m)
    check(not wrong_n, f"n = N_phase - 2m at every tau (wrong at m = {wrong_n})")
    check(len(allan["tau_s"]) == int(np.log2(count // 2)) + 1, "the octave grid up to 2m <= N")
    check(worst < 1e-9, f"ADEV within 1e-9 of numpy at every tau (worst {worst:.2e})")


def emitted_model_is_honest(tmp):
    """--out's [[sensor]] block, put into the bench, gives a reference whose sigma fits the unit's own data: the
    unit's errors in the emitted model's sigmas have an RMS near 1, where the default model's are far off."""
    write_truth(f"{tmp}/honest-truth.csv", 4000, 20)
    head = '[truth]\nsource = "csv"\nfile = "honest-truth.csv"\n'
    with open(f"{tmp}/unit.toml", "w") as f:
        f.write(head + '[[sensor]]\nname = "baro"\ntype = "baro_altimeter"\ntime_constant_s = 0.6\n'
                "time_constant_pressure_exponent = 0\nbias_sigma_m = 0\nsigma_h0_m = 1.5\nsigma_a_m_per_km = 0\n"
                "sigma_b_m_per_km2 = 0\nmarkov_sigma_m = 2.5\nmarkov_tau_s = 40\n")
    with open(f"{tmp}/default.toml", "w") as f:
        f.write(head + '[[sensor]]\nname = "baro"\ntype = "baro_altimeter"\n')
    run("simulate", f"{tmp}/unit.toml", "--duration", "4000", "--rate", "20", "--out", f"{tmp}/unit.csv", "--quiet")
    run("identify", f"{tmp}/unit.csv", "--sensor", "baro", "--config", f"{tmp}/default.toml", "--out",
        f"{tmp}/model.toml")
    with open(f"{tmp}/emitted.toml", "w") as f:
        f.write(head + open(f"{tmp}/model.toml").read())

    def nrms(config):
        r = run("simulate", config, "--duration", "4000", "--rate", "20", "--out", f"{config}.csv", "--quiet",
                "--reference")
        check(r.returncode == 0, "simulate --reference " + r.stderr.strip())
        unit = np.genfromtxt(f"{tmp}/unit.csv", delimiter=",", names=True)
        ref = np.genfromtxt(f"{config}.csv", delimiter=",", names=True)
        z = (unit["baroaltitude_m"] - ref["baroaltitude_mexpected"]) / ref["baroaltitude_msigma"]
        return float(np.sqrt(np.mean(z * z)))

    emitted, default = nrms(f"{tmp}/emitted.toml"), nrms(f"{tmp}/default.toml")
    check(0.6 < emitted < 1.4 and abs(emitted - 1) < abs(default - 1),
          f"the emitted model's sigma is honest: RMS of error/sigma {emitted:.2f} (the default model's {default:.2f})")


def bad_inputs(tmp):
    def expect_2(args, words, what):
        r = run("identify", *args)
        check(r.returncode == 2 and words in r.stderr, f"{what}: exit 2 '{r.stderr.strip()}'")
    with open(f"{tmp}/const.csv", "w") as f:
        f.write("t_s,value,truth\n" + "".join(f"{k * 0.1:.1f},5,{k % 50}\n" for k in range(1000)))
    expect_2([f"{tmp}/const.csv", "--sensor", "u"], "constant signal", "a constant signal")
    with open(f"{tmp}/nan.csv", "w") as f:
        f.write("t_s,value,truth\n" + "".join(f"{k * 0.1:.1f},{'nan' if k == 7 else k},{k}\n" for k in range(1000)))
    expect_2([f"{tmp}/nan.csv", "--sensor", "u"], "not a finite number", "a NaN row")
    with open(f"{tmp}/short.csv", "w") as f:
        f.write("t_s,value,truth\n" + "".join(f"{k * 0.1:.1f},{k},{k}\n" for k in range(50)))
    expect_2([f"{tmp}/short.csv", "--sensor", "u"], "too short", "a too-short record")
    with open(f"{tmp}/notruth.csv", "w") as f:
        f.write("t_s,value\n" + "".join(f"{k * 0.1:.1f},{k}\n" for k in range(1000)))
    expect_2([f"{tmp}/notruth.csv", "--sensor", "u"], "no truth", "a CSV without truth")
    db = sqlite3.connect(f"{tmp}/RUN.db")
    db.executescript("CREATE TABLE meta(key TEXT, value TEXT); CREATE TABLE config(path TEXT, text TEXT);"
                     "CREATE TABLE parameters(idx INTEGER, name TEXT, model TEXT, sensor TEXT, unit TEXT);"
                     "CREATE TABLE samples(parameter INTEGER, t_capture_s REAL, measured REAL, silent INTEGER);")
    db.commit()
    db.close()
    expect_2([f"{tmp}/RUN.db", "--sensor", "baro"], "record without truth", "a record without truth")
    with open(f"{tmp}/still.csv", "w") as f:
        f.write("t_s,value,truth\n" + "".join(f"{k * 0.1:.1f},{3 + 0.1 * ((k * 7919) % 13 - 6)},3\n" for k in range(2000)))
    r = run("identify", f"{tmp}/still.csv", "--sensor", "u", "--json")
    out = strict_json(r.stdout)["outputs"][0]
    check(r.returncode == 0 and not out["dynamics"]["identifiable"] and
          out["dynamics"]["reason"].startswith("not identifiable: the truth has no excitation"),
          "a still truth: dynamics not identifiable, JSON without NaN")


with tempfile.TemporaryDirectory(prefix="hilgate-identify-") as tmp:
    air_data_recovery(tmp)
    baro_recovery(tmp)
    grading_fails_outside_the_seed(tmp)
    adev_matches_numpy(tmp)
    emitted_model_is_honest(tmp)
    bad_inputs(tmp)

print(f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
