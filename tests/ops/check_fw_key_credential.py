#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""[ops] strider-fw's operator key from a systemd credential (--key-credential NAME: $CREDENTIALS_DIRECTORY/NAME, as
strider-fw.service's LoadCredential= hands it over), checked before the drivers are enabled. Each case runs strider-fw
against socketpair ends that nobody answers (start-up then fails after --probe-timeout, exit 1), with the link on
memq://: what the key handling said and the exit status are the checks.

  valid key (mode 0400, as systemd makes it)      -> key loaded (no 'no operator key'), reaches start-up (exit 1)
  credential 'none' (SetCredential= fallback)      -> 'no operator key ... none', reaches start-up (exit 1)
  bad credential (5 bytes)                         -> exit 2 naming the credential file and its size
  no $CREDENTIALS_DIRECTORY                        -> exit 2 naming it
  --key-credential with --key-file                 -> exit 2
usage: check_fw_key_credential.py --fw FW --ctl CTL --work DIR"""
import argparse
import os
import shutil
import socket
import subprocess
import sys

FAILS = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        FAILS.append(what)


def fw(a, extra, env_dir):
    pairs = [socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET) for _ in range(5)]
    fds = [p.fileno() for p, _ in pairs]
    env = dict(os.environ)
    env.pop("CREDENTIALS_DIRECTORY", None)
    if env_dir is not None:
        env["CREDENTIALS_DIRECTORY"] = env_dir
    r = subprocess.run([a.fw, "--transport", "socketpair-fd", "--bus-fds", ",".join(map(str, fds)), "--probe-timeout",
                        "0.1", "--scenario", "stand", "--lcm-url", "memq://"] + extra,
                       pass_fds=fds, capture_output=True, text=True, env=env, timeout=60)
    for p, q in pairs:
        p.close()
        q.close()
    return r.returncode, r.stderr


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for f in ("--fw", "--ctl", "--work"):
        p.add_argument(f, required=True)
    a = p.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    creds = os.path.join(a.work, "creds")
    os.makedirs(creds)
    cred = os.path.join(creds, "operator.key")
    subprocess.run([a.ctl, "keygen", cred], check=True, capture_output=True)
    os.chmod(cred, 0o400)
    rc, err = fw(a, ["--key-credential", "operator.key"], creds)
    check(rc == 1 and "no operator key" not in err and "start-up failed" in err,
          "valid credential: key loaded, start-up reached (exit %d): %s" % (rc, err.strip().splitlines()[-1][:90]))

    os.chmod(cred, 0o600)
    with open(cred, "w") as f:
        f.write("none")
    os.chmod(cred, 0o400)
    rc, err = fw(a, ["--key-credential", "operator.key"], creds)
    check(rc == 1 and "no operator key (credential 'operator.key' is 'none'" in err,
          "credential 'none': runs without a key (exit %d): %s" % (rc, err.strip().splitlines()[0][:110]))

    os.chmod(cred, 0o600)
    with open(cred, "w") as f:
        f.write("short")
    os.chmod(cred, 0o400)
    rc, err = fw(a, ["--key-credential", "operator.key"], creds)
    check(rc == 2 and cred in err and "holds 5 bytes" in err, "bad credential: exit %d: %s" % (rc, err.strip()[:120]))

    rc, err = fw(a, ["--key-credential", "operator.key"], None)
    check(rc == 2 and "CREDENTIALS_DIRECTORY" in err, "no $CREDENTIALS_DIRECTORY: exit %d: %s" % (rc, err.strip()[:100]))

    rc, err = fw(a, ["--key-credential", "operator.key", "--key-file", cred], creds)
    check(rc == 2 and "exclude each other" in err, "--key-credential with --key-file: exit %d" % rc)
    rc, err = fw(a, ["--obstacle-port", "7001"], None)
    check(rc == 2 and "--obstacle-port and --lcm-url exclude each other" in err,
          "--obstacle-port with --lcm-url: exit %d" % rc)
    print("fw_key_credential: %d checks failed" % len(FAILS) if FAILS else "fw_key_credential: all checks passed")
    return 1 if FAILS else 0


if __name__ == "__main__":
    sys.exit(main())
