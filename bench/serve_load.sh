#!/usr/bin/env bash
# Load on `d2m serve`: N concurrent uploads (default 20) of 3-minute songs with 2 workers. Reports how
# many finished, lost or duplicated jobs, the p50 / p95 time from upload to result, the server's peak
# RSS and that of its job processes (each job runs in one), sampled every 0.1 s. Also the time to the first dance of a 4-minute song with the salsa library (when
# ../shared/data is there).  Usage: bench/serve_load.sh [BUILD_DIR] [N]
set -euo pipefail
build=${1:-build/release}
n=${2:-20}
d2m="$(cd "$build" && pwd)/d2m"
tmp=$(mktemp -d)
trap 'kill $server 2>/dev/null || true; rm -rf "$tmp"' EXIT
# Songs: demo songs at different tempi and seeds, each looped to 3 minutes.
for i in $(seq 1 "$n"); do
  "$d2m" demo-song -o "$tmp/s$i.wav" --bpm $((96 + 3 * i)) --seed "$i" > /dev/null
  /usr/bin/python3 - "$tmp/s$i.wav" 180 <<'PY'
import sys, wave
path, seconds = sys.argv[1], float(sys.argv[2])
r = wave.open(path, 'rb'); p = r.getparams(); d = r.readframes(r.getnframes()); r.close()
need = int(seconds * p.framerate) * p.sampwidth * p.nchannels
w = wave.open(path, 'wb'); w.setparams(p); w.writeframes((d * (need // len(d) + 1))[:need]); w.close()
PY
done
motions=()
salsa=../shared/data/mocap/cmu-salsa
if [ -d "$salsa" ]; then
  "$d2m" motion-db build "$salsa" --fps 60 -o "$tmp/salsa.d2mdb" > /dev/null
  motions=(--motions "$tmp/salsa.d2mdb")
fi
"$d2m" serve --port 0 --data "$tmp/data" --workers 2 --max-queue 100 "${motions[@]}" > "$tmp/serve.log" 2>&1 &
server=$!
for _ in $(seq 100); do grep -q listening "$tmp/serve.log" && break; sleep 0.1; done
url=$(grep -o "http://[0-9.:]*/" "$tmp/serve.log")
/usr/bin/python3 - "$url" "$tmp" "$n" "$server" "${#motions[@]}" <<'PY'
import json, statistics, sys, threading, time, urllib.request, uuid
url, tmp, n, pid, have_salsa = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], int(sys.argv[5]) > 0

def post(path, motions=None):
    boundary = uuid.uuid4().hex
    parts = []
    fields = {"motions": motions} if motions else {}
    for k, v in fields.items():
        parts.append(f'--{boundary}\r\nContent-Disposition: form-data; name="{k}"\r\n\r\n{v}\r\n'.encode())
    parts.append(f'--{boundary}\r\nContent-Disposition: form-data; name="audio"; filename="song.wav"\r\n'
                 f'Content-Type: audio/wav\r\n\r\n'.encode() + open(path, 'rb').read() + b'\r\n')
    body = b''.join(parts) + f'--{boundary}--\r\n'.encode()
    req = urllib.request.Request(url + 'api/jobs', data=body, headers={'Content-Type': f'multipart/form-data; boundary={boundary}'})
    return json.load(urllib.request.urlopen(req, timeout=600))

def rss_peak_mb():
    for line in open(f'/proc/{pid}/status'):
        if line.startswith('VmHWM'):
            return int(line.split()[1]) / 1024

def rss_mb(p):
    try:
        for line in open(f'/proc/{p}/status'):
            if line.startswith('VmRSS'):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return 0.0

def job_pids():
    import glob
    pids = []
    for f in glob.glob(f'/proc/{pid}/task/*/children'):
        pids += open(f).read().split()
    # Just after fork a child is still a copy of the server (its RSS is the server's): only count jobs.
    def is_job(p):
        try:
            return b'serve-job' in open(f'/proc/{p}/cmdline', 'rb').read()
        except OSError:
            return False
    return [p for p in pids if is_job(p)]

peak = {'job': 0.0, 'total': 0.0}
sampling = True
def sampler():
    while sampling:
        jobs = [rss_mb(p) for p in job_pids()]
        peak['job'] = max([peak['job']] + jobs)
        peak['total'] = max(peak['total'], rss_mb(pid) + sum(jobs))
        time.sleep(0.1)
threading.Thread(target=sampler, daemon=True).start()

results, lock = {}, threading.Lock()
def client(i):
    t0 = time.time()
    job = post(f'{tmp}/s{i}.wav')
    t_up = time.time()
    while True:
        st = json.load(urllib.request.urlopen(url + 'api/jobs/' + job['id']))
        if st['state'] in ('done', 'failed'):
            break
        time.sleep(0.2)
    with lock:
        results[i] = (job['id'], st['state'], time.time() - t_up, t_up - t0)

start = time.time()
threads = [threading.Thread(target=client, args=(i,)) for i in range(1, n + 1)]
for t in threads: t.start()
for t in threads: t.join()
wall = time.time() - start
ids = [r[0] for r in results.values()]
done = sum(r[1] == 'done' for r in results.values())
lat = sorted(r[2] for r in results.values())
q = lambda p: lat[min(len(lat) - 1, int(round(p * (len(lat) - 1))))]
print(f'{n} concurrent uploads of 3-minute songs, 2 workers: {done} done, {n - done} failed or lost, '
      f'{len(ids) - len(set(ids))} duplicated ids; upload to result p50 {q(0.5):.1f} s, p95 {q(0.95):.1f} s, '
      f'all in {wall:.1f} s; server peak RSS {rss_peak_mb():.0f} MB, one job process at most {peak["job"]:.0f} MB, '
      f'server and jobs together at most {peak["total"]:.0f} MB')
if have_salsa:
    import wave
    r = wave.open(f'{tmp}/s1.wav', 'rb'); p = r.getparams(); d = r.readframes(r.getnframes()); r.close()
    need = 240 * p.framerate * p.sampwidth
    w = wave.open(f'{tmp}/four.wav', 'wb'); w.setparams(p); w.writeframes((d * 2)[:need]); w.close()
    t0 = time.time()
    job = post(f'{tmp}/four.wav', 'salsa')
    t_up = time.time()
    import os
    first = f'{tmp}/data/jobs/{job["id"]}/dance-1.bvh'
    while not os.path.exists(first):
        time.sleep(0.02)
    t_first = time.time()
    while json.load(urllib.request.urlopen(url + 'api/jobs/' + job['id']))['state'] not in ('done', 'failed'):
        time.sleep(0.05)
    print(f'a 4-minute song with the salsa library, idle server: upload answered in {t_up - t0:.2f} s (with the format check), '
          f'first dance {t_first - t_up:.2f} s after that, job done {time.time() - t_up:.2f} s after it')
PY
