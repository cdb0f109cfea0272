#!/usr/bin/env bash
# Validates docker/ without a Docker engine or a cluster:
#   1. docker/docker-compose.yml passes `docker-compose config` and has the
#      planner / loadtest / prometheus topology the README describes;
#   2. every apt package the Dockerfiles install (docker/Dockerfile's runtime
#      list and, as it runs scripts/install-deps.sh, those lists;
#      docker/prometheus.Dockerfile's) has an apt candidate;
#   3. every file the Dockerfile COPYs exists and is let through by
#      docker/Dockerfile.dockerignore, every source folder the top-level
#      CMakeLists.txt builds is copied, and every program the image runs has
#      an install(TARGETS ...) rule;
#   4. docker/k8s/*.yaml parse, and the Deployment, headless Service and
#      volume claim have the fields the deployment relies on;
#   5. docker/prometheus.yml parses and scrapes the planner's metrics port.
# Needs Debian packages docker-compose, python3, python3-yaml and apt's lists
# (apt-get update). Uses `kubectl kustomize` too when kubectl is installed.
# Usage: bash scripts/check-deploy.sh      Exit status 0 = all checks passed.
set -uo pipefail
cd "$(dirname "$0")/.." || exit 2

FAILURES=0
fail() {  # one FAIL line per line of the message
  while IFS= read -r line; do echo "check-deploy: FAIL: $line" >&2; done <<<"$*"
  FAILURES=$((FAILURES + 1))
}
ok() { echo "check-deploy: ok: $*"; }

need() {  # need TOOL PACKAGE
  if ! command -v "$1" >/dev/null 2>&1; then
    echo "check-deploy: FAIL: '$1' not found; install Debian package $2" >&2
    exit 2
  fi
}
need docker-compose docker-compose
need apt-cache apt
need python3 python3
if ! python3 -c 'import yaml' 2>/dev/null; then
  echo "check-deploy: FAIL: python3 cannot import yaml; install Debian package python3-yaml" >&2
  exit 2
fi

COMPOSE=docker/docker-compose.yml
DOCKERFILE=docker/Dockerfile
PROM_DOCKERFILE=docker/prometheus.Dockerfile  # Its build context is docker/.
for f in "$COMPOSE" "$DOCKERFILE" "$PROM_DOCKERFILE" docker/prometheus.yml docker/k8s/kustomization.yaml; do
  [ -f "$f" ] || fail "$f is missing"
done

# --- 1. Compose file ---------------------------------------------------------
# Variables the file interpolates must not leak in from the caller's shell.
unset DPNAV_IMAGE DPNAV_WORKERS DPNAV_SHUTDOWN_GRACE DPNAV_PUBLISH_ADDR PROMETHEUS_IMAGE \
  DPNAV_GRPC_PORTS DPNAV_METRICS_PORTS PROMETHEUS_PORT \
  LOADTEST_TARGET LOADTEST_MAP LOADTEST_REQUESTS LOADTEST_SEED LOADTEST_CONCURRENCY \
  LOADTEST_RATE LOADTEST_DURATION
if out=$(docker-compose -f "$COMPOSE" config -q 2>&1); then
  ok "docker-compose config accepts $COMPOSE"
else
  fail "docker-compose -f $COMPOSE config -q:"$'\n'"$out"
fi
if resolved=$(docker-compose -f "$COMPOSE" --profile loadtest --profile monitoring config 2>/dev/null); then
  if msg=$(python3 - "$resolved" <<'EOF'
import sys, yaml
c = yaml.safe_load(sys.argv[1])
s = c.get("services", {})
errs = []
for name in ("planner", "loadtest", "prometheus"):
    if name not in s:
        errs.append(f"service '{name}' is missing")
p = s.get("planner", {})
env = p.get("environment", {}) or {}
store = env.get("DPNAV_MAP_STORE")
replicas = (p.get("deploy") or {}).get("replicas", p.get("scale", 1))
if int(replicas) < 2:
    errs.append(f"planner runs {replicas} replica(s); the topology needs several")
vols = c.get("volumes") or {}
mounts = [v for v in p.get("volumes", []) if isinstance(v, str)]
if not any(m.split(":")[0] in vols and m.split(":")[1] == store for m in mounts):
    errs.append(f"planner does not mount a named volume at DPNAV_MAP_STORE ({store})")
targets = {str(x).split(":")[-1].split("/")[0] for x in p.get("ports", [])}
for port in (env.get("DPNAV_PORT"), env.get("DPNAV_METRICS_PORT")):
    if port not in targets:
        errs.append(f"planner does not publish container port {port}")
if "loadtest" not in (s.get("loadtest", {}).get("profiles") or []):
    errs.append("loadtest is not under profile 'loadtest'")
if "monitoring" not in (s.get("prometheus", {}).get("profiles") or []):
    errs.append("prometheus is not under profile 'monitoring'")
target = (s.get("loadtest", {}).get("environment") or {}).get("LOADTEST_TARGET", "")
if not target.startswith("dns:///planner:"):
    errs.append(f"loadtest target {target!r} is not dns:///planner:PORT")
print("\n".join(errs))
sys.exit(1 if errs else 0)
EOF
  ); then
    ok "compose topology: planner replicas on a shared named volume, loadtest and prometheus profiles"
  else
    fail "compose topology: $msg"
  fi
fi

# --- 2. Apt packages ----------------------------------------------------------
# Every package after `apt-get install` in the Dockerfile (continuation lines
# joined, options and shell operators skipped), plus scripts/install-deps.sh's
# PACKAGES=( ... ) list when the Dockerfile runs it.
PKGS=$(python3 - "$DOCKERFILE" "$PROM_DOCKERFILE" <<'EOF'
import re, sys
text = "\n".join(open(f).read() for f in sys.argv[1:])
text = re.sub(r"\\\n", " ", re.sub(r"(?m)^\s*#.*\n", "", text))
pkgs = []
for m in re.finditer(r"apt-get\s+install\b([^\n]*)", text):
    for tok in m.group(1).split():
        if tok in ("&&", "||", ";", "|") or tok.endswith(";"):
            break
        if not tok.startswith("-") and re.fullmatch(r"[a-z0-9][a-z0-9+.-]*", tok):
            pkgs.append(tok)
if "scripts/install-deps.sh" in text:
    # Its NAME_PACKAGES=( ... ) lists (the build stage takes a subset of
    # them; checking all keeps the one list honest).
    deps = open("scripts/install-deps.sh").read()
    for m in re.finditer(r"\b[A-Z_]*PACKAGES=\(\n(.*?)\n\)", deps, re.S):
        for line in m.group(1).splitlines():
            pkgs += [t for t in line.split("#")[0].split()
                     if re.fullmatch(r"[a-z0-9][a-z0-9+.-]*", t)]
print(" ".join(dict.fromkeys(pkgs)))
EOF
)
if [ -z "$PKGS" ]; then
  fail "found no apt packages in $DOCKERFILE"
else
  # One apt-cache call for all (it is slow to start): a package section is
  # "NAME:" then "  Candidate: VERSION"; unknown names get no section at all.
  # shellcheck disable=SC2086
  have=$(apt-cache policy $PKGS 2>/dev/null |
    awk '/^[^ ].*:$/ {name = substr($0, 1, length($0) - 1)}
         /^  Candidate:/ && $2 != "(none)" {print name}')
  missing=()
  for p in $PKGS; do
    grep -qxF "$p" <<<"$have" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    ok "all $(echo "$PKGS" | wc -w) apt packages of the image have a candidate"
  else
    fail "no apt candidate (misspelt, not in Debian 12, or run apt-get update first): ${missing[*]}"
  fi
fi

# --- 3. Files the Dockerfile copies -------------------------------------------
if msg=$(python3 - "$DOCKERFILE" <<'EOF'
import fnmatch, json, os, re, sys
df = sys.argv[1]
text = re.sub(r"\\\n", " ", open(df).read())
ignore = os.path.join(os.path.dirname(df), os.path.basename(df) + ".dockerignore")
allow = []
if os.path.exists(ignore):
    allow = [l[1:].strip().rstrip("/") for l in open(ignore) if l.startswith("!")]
errs, copied = [], set()
for line in text.splitlines():
    m = re.match(r"\s*(COPY|ADD)\s+(.*)", line, re.I)
    if not m:
        continue
    args = m.group(2).strip()
    if args.startswith("["):
        parts = json.loads(args)
    else:
        parts = args.split()
    if any(a.startswith("--from") for a in parts):
        continue
    parts = [a for a in parts if not a.startswith("--")]
    for src in parts[:-1]:
        path = src.rstrip("/") or "."
        copied.add(path)
        if not os.path.exists(path):
            errs.append(f"{df} copies '{src}', which is not in the repository")
        elif allow and not any(path == a or path.startswith(a + "/") or fnmatch.fnmatch(path, a)
                               for a in allow):
            errs.append(f"{ignore} keeps '{src}' out of the build context")
# Every folder the top-level build descends into (tests/... and bench/ are off).
cm = open("CMakeLists.txt").read()
for d in re.findall(r"add_subdirectory\(\s*([^\s)]+)", cm):
    if d.split("/")[0] not in ("tests", "bench") and d not in copied:
        errs.append(f"CMakeLists.txt builds '{d}/' but {df} does not copy it")
for inc in re.findall(r"include\(\s*([^\s)]+\.cmake)", cm):
    top = inc.split("/")[0]
    if top not in copied and inc not in copied:
        errs.append(f"CMakeLists.txt includes '{inc}' but {df} does not copy it")
# Every program the image runs from /usr/local/bin must have an install rule
# in the folders it copies (the image build takes them from `cmake --install`).
rules = ""
for top in copied:
    for root, _, files in os.walk(top) if os.path.isdir(top) else []:
        for f in files:
            if f == "CMakeLists.txt" or f.endswith(".cmake"):
                rules += open(os.path.join(root, f)).read()
if os.path.exists("CMakeLists.txt"):
    rules += cm
installed = set()
for m in re.finditer(r"install\s*\(\s*TARGETS\s+([^)]*)\)", rules):
    installed.update(m.group(1).split())
for prog in sorted(set(re.findall(r"/usr/local/bin/([A-Za-z0-9_.-]+)", text))):
    if prog not in installed:
        errs.append(f"{df} runs /usr/local/bin/{prog}, but no CMake file has install(TARGETS {prog} ...)")
print("\n".join(errs))
sys.exit(1 if errs else 0)
EOF
); then
  ok "every file $DOCKERFILE copies exists and is in the build context"
else
  fail "$msg"
fi

for src in $(sed -n 's/^COPY[[:space:]]\+\([^-][^[:space:]]*\)[[:space:]].*/\1/p' "$PROM_DOCKERFILE"); do
  [ -e "docker/$src" ] || fail "$PROM_DOCKERFILE copies '$src', which is not in docker/"
done

# --- 4. Kubernetes manifests --------------------------------------------------
if msg=$(python3 - docker/k8s <<'EOF'
import glob, os, sys, yaml
d = sys.argv[1]
errs, docs = [], {}
for f in sorted(glob.glob(os.path.join(d, "*.yaml")) + glob.glob(os.path.join(d, "*.yml"))):
    try:
        for doc in yaml.safe_load_all(open(f)):
            if doc is None:
                continue
            for key in ("apiVersion", "kind"):
                if key not in doc:
                    errs.append(f"{f}: a document without '{key}'")
            docs.setdefault(doc.get("kind"), []).append((f, doc))
    except yaml.YAMLError as e:
        errs.append(f"{f}: {e}")
for f, k in docs.get("Kustomization", []):
    for r in k.get("resources", []):
        if not os.path.exists(os.path.join(d, r)):
            errs.append(f"{f}: resource {r} does not exist")
dep = [doc for _, doc in docs.get("Deployment", [])]
if not dep:
    errs.append("no Deployment")
for doc in dep:
    pod = doc["spec"]["template"]["spec"]
    sc = pod.get("securityContext", {})
    if not sc.get("runAsNonRoot"):
        errs.append("Deployment: pod securityContext lacks runAsNonRoot: true")
    for c in pod["containers"]:
        for probe in ("livenessProbe", "readinessProbe"):
            if "grpc" not in (c.get(probe) or {}):
                errs.append(f"Deployment: container {c['name']} has no gRPC {probe}")
        if "resources" not in c:
            errs.append(f"Deployment: container {c['name']} has no resources")
svc = [doc for _, doc in docs.get("Service", [])]
if not any(s["spec"].get("clusterIP") == "None" for s in svc):
    errs.append("no headless Service (clusterIP: None)")
pvc = [doc for _, doc in docs.get("PersistentVolumeClaim", [])]
if not any("ReadWriteMany" in p["spec"].get("accessModes", []) for p in pvc):
    errs.append("no ReadWriteMany PersistentVolumeClaim for the shared store")
print("\n".join(errs))
sys.exit(1 if errs else 0)
EOF
); then
  ok "docker/k8s manifests parse (Deployment with gRPC probes, headless Service, RWX claim)"
else
  fail "$msg"
fi
if command -v kubectl >/dev/null 2>&1; then
  if out=$(kubectl kustomize docker/k8s 2>&1 >/dev/null); then
    ok "kubectl kustomize docker/k8s builds"
  else
    fail "kubectl kustomize docker/k8s: $out"
  fi
fi

# --- 5. Prometheus configuration -----------------------------------------------
if msg=$(python3 - docker/prometheus.yml "$COMPOSE" <<'EOF'
import sys, yaml
errs = []
try:
    p = yaml.safe_load(open(sys.argv[1]))
    c = yaml.safe_load(open(sys.argv[2]))
    port = int(c["services"]["planner"]["environment"]["DPNAV_METRICS_PORT"])
    sds = [s for job in p.get("scrape_configs", []) for s in job.get("dns_sd_configs", [])]
    if not any("planner" in s.get("names", []) and int(s.get("port", -1)) == port for s in sds):
        errs.append(f"{sys.argv[1]}: no dns_sd_configs entry for 'planner' on port {port}")
except (yaml.YAMLError, KeyError, TypeError, ValueError) as e:
    errs.append(f"{sys.argv[1]}: {e!r}")
print("\n".join(errs))
sys.exit(1 if errs else 0)
EOF
); then
  ok "docker/prometheus.yml scrapes every planner replica"
else
  fail "$msg"
fi
if command -v promtool >/dev/null 2>&1; then
  if out=$(promtool check config docker/prometheus.yml 2>&1); then
    ok "promtool check config docker/prometheus.yml"
  else
    fail "promtool check config docker/prometheus.yml: $out"
  fi
fi

if [ "$FAILURES" -ne 0 ]; then
  echo "check-deploy: $FAILURES check(s) failed" >&2
  exit 1
fi
echo "check-deploy: all checks passed"
