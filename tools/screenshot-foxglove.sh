#!/bin/sh
# Screenshot of Foxglove Studio's 3D panel showing an undulate recording, without a display (a
# documentation tool, not a test): screenshot-foxglove.sh MCAP PNG [TIME_S]
#
# TIME_S is the playback time shown, in seconds of simulated time (the recordings' log times are
# simulated nanoseconds from 0); by default the end of the recording.
#
# Foxglove Studio here is @foxglove/studio-base 1.48.0 from npm: the app's core, prebuilt by
# webpack as a UMD bundle (assets/index.js with its chunks, workers and wasm) that leaves React 17
# external. No built web app of Foxglove Studio, nor of its fork Lichtblick, is on npm
# (@lichtblick/suite is only the extension API's types), so this script writes the small host
# page that Foxglove's own studio-web package was: React and ReactDOM from their UMD builds, then
# App with in-memory settings and layout storage and the MCAP data sources. One node process
# serves that page, the bundle and the recording on a free loopback port (with HTTP Range
# requests, which the remote-file data source reads by), opens
#   /index.html?layoutId=undulate&ds=remote-file&ds.url=<the recording>&time=<TIME_S>
# in headless Chromium (playwright-core; WebGL on SwiftShader) and takes the screenshot.
#
# The layout is one 3D panel, display frame `lab` (the camera fixed in it), seen from -Y with Z
# up so that a 2D run's X-Z plane faces the camera; /scene/body and /scene/wake shown, the wake
# coloured by `gamma` (turbo colour map over +-GAMMA, by default the 90th percentile of |gamma|
# in the wake shown: a few strong vortices would otherwise stretch the scale so that all the
# others look alike); a 0.5-spaced grid in the lab's X-Z plane; the camera on the body frame's
# origin at TIME_S (read from /scene/body_frame), shifted by SHIFT (default 1.6) in +X toward
# the wake, at DISTANCE (default 3.4). LAYOUT=FILE.json replaces the whole layout (a Foxglove
# layout's data; it must name its panels in "layout").
#
# Needs node and npm, Debian's chromium (installed here when missing) and, in $FOXGLOVE_CACHE
# (default ~/.cache/undulate-foxglove), the npm packages pinned below, installed on first use.
# SIZE=WxH (default 1600x900); WAIT (seconds to let the panel draw once the data has loaded,
# default 8).
set -eu
if [ $# -lt 2 ]; then
    echo "usage: $0 MCAP PNG [TIME_S]" >&2
    exit 2
fi
mcap=$1
png=$2
time_s=${3:-}
[ -f "$mcap" ] || { echo "$0: no such file: $mcap" >&2; exit 2; }
cache=${FOXGLOVE_CACHE:-$HOME/.cache/undulate-foxglove}

apt_install() {
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@"
}
command -v node >/dev/null && command -v npm >/dev/null || apt_install nodejs npm
command -v chromium >/dev/null || apt_install chromium fonts-liberation

# Idempotent: npm runs only when a pinned package is missing or at another version.
pins="@foxglove/studio-base@1.48.0 react@17.0.2 react-dom@17.0.2 playwright-core@1.66.0
@mcap/core@2.2.2 fzstd@0.1.1"
mkdir -p "$cache"
[ -f "$cache/package.json" ] || echo '{"private": true}' >"$cache/package.json"
for pin in $pins; do
    name=${pin%@*}
    have=$(node -p "require('$cache/node_modules/$name/package.json').version" 2>/dev/null || true)
    if [ "$have" != "${pin##*@}" ]; then
        # shellcheck disable=SC2086 # one word per package
        npm install --prefix "$cache" --no-audit --no-fund --loglevel=error $pins
        break
    fi
done

site=$(mktemp -d)
trap 'rm -rf "$site"' EXIT INT TERM

cat >"$site/index.html" <<'EOF'
<!doctype html>
<html><head><meta charset="utf-8"><title>Foxglove Studio</title>
<style>html,body,#root{margin:0;height:100%;width:100%;overflow:hidden}</style></head>
<body><div id="root"></div>
<script src="/react/umd/react.production.min.js"></script>
<script src="/react-dom/umd/react-dom.production.min.js"></script>
<!-- the bundle's UMD wrapper takes its externals from these globals -->
<script>window.react = window.React; window["react-dom"] = window.ReactDOM;</script>
<script src="/studio-base/assets/index.js"></script>
<script src="/boot.js"></script>
</body></html>
EOF

# What Foxglove's studio-web entry point did, in plain JS: the bundle has put its exports (App,
# the data source factories, initI18n) on `self`.
cat >"$site/boot.js" <<'EOF'
(async () => {
  class MemoryAppConfiguration {
    constructor(values) { this.values = new Map(Object.entries(values)); this.listeners = new Map(); }
    get(key) { return this.values.get(key); }
    async set(key, value) {
      this.values.set(key, value);
      for (const cb of this.listeners.get(key) ?? []) cb(value);
    }
    addChangeListener(key, cb) {
      if (!this.listeners.has(key)) this.listeners.set(key, new Set());
      this.listeners.get(key).add(cb);
    }
    removeChangeListener(key, cb) { this.listeners.get(key)?.delete(cb); }
  }
  class MemoryLayoutStorage {
    constructor() { this.layouts = new Map(); }
    async list(ns) { return [...this.layouts.values()].filter((e) => e.ns === ns).map((e) => e.layout); }
    async get(ns, id) { return this.layouts.get(ns + "/" + id)?.layout; }
    async put(ns, layout) { this.layouts.set(ns + "/" + layout.id, { ns, layout }); return layout; }
    async delete(ns, id) { this.layouts.delete(ns + "/" + id); }
    async importLayouts() {}
    async migrateUnnamespacedLayouts() {}
  }
  const layoutStorage = new MemoryLayoutStorage();
  await layoutStorage.put("local", {
    id: "undulate", name: "undulate", permission: "CREATOR_WRITE",
    baseline: { data: await (await fetch("/layout.json")).json(), savedAt: new Date().toISOString() },
    working: undefined, syncInfo: undefined,
  });
  await initI18n();
  const appConfiguration = new MemoryAppConfiguration({
    colorScheme: "dark", timezone: "UTC", hideSignInPrompt: true, "ui.open-dialog-startup": false,
    "telemetry.telemetryEnabled": false, "telemetry.crashReportingEnabled": false,
  });
  ReactDOM.render(
    React.createElement(App, {
      deepLinks: [window.location.href],
      dataSources: [new McapLocalDataSourceFactory(), new RemoteDataSourceFactory()],
      appConfiguration, layoutStorage, extensionLoaders: [],
      enableLaunchPreferenceScreen: false, enableGlobalCss: true,
    }),
    document.getElementById("root"),
  );
})().catch((e) => { console.error("boot failed: " + (e && e.stack || e)); });
EOF

cat >"$site/shot.js" <<'EOF'
// node shot.js SITE MODULES MCAP PNG TIME_S|""  (settings from the environment, as above)
const fs = require("fs"), http = require("http"), path = require("path");
const [site, modules, mcap, png, timeArg] = process.argv.slice(2);
const need = (name) => require(path.join(modules, name));
const { chromium } = need("playwright-core");
const { McapIndexedReader } = need("@mcap/core");
const fzstd = need("fzstd");
const env = (name, dflt) => (process.env[name] ? Number(process.env[name]) : dflt);

// The fields of a protobuf message as {number: [values]} (doubles for wire type 1): enough for
// foxglove.FrameTransform and foxglove.PointCloud.
function protoFields(buf) {
  const out = {};
  let i = 0;
  const varint = () => {
    let v = 0n, s = 0n;
    for (;;) { const b = buf[i++]; v |= BigInt(b & 0x7f) << s; s += 7n; if (!(b & 0x80)) return v; }
  };
  while (i < buf.length) {
    const key = Number(varint()), wire = key & 7;
    let v;
    if (wire === 0) v = varint();
    else if (wire === 1) { v = buf.readDoubleLE(i); i += 8; }
    else if (wire === 2) { const n = Number(varint()); v = buf.subarray(i, i + n); i += n; }
    else if (wire === 5) { v = buf.readUInt32LE(i); i += 4; }
    else throw new Error(`protobuf wire type ${wire}`);
    (out[key >> 3] ??= []).push(v);
  }
  return out;
}

// From the recording: the time shown (default its end), the body frame's origin then and the
// wake's gamma values then.
async function scene(file) {
  const fd = await fs.promises.open(file, "r");
  const readable = {
    size: async () => BigInt((await fd.stat()).size),
    read: async (offset, length) => {
      const b = Buffer.alloc(Number(length));
      await fd.read(b, 0, b.length, Number(offset));
      return b;
    },
  };
  try {
    const reader = await McapIndexedReader.Initialize({
      readable, decompressHandlers: { zstd: (b, n) => fzstd.decompress(b, new Uint8Array(Number(n))) },
    });
    const ns = timeArg !== "" ? BigInt(Math.round(Number(timeArg) * 1e9)) : reader.statistics.messageEndTime;
    const last = async (topic) => {
      for await (const m of reader.readMessages({ topics: [topic], endTime: ns, reverse: true })) {
        return protoFields(Buffer.from(m.data));
      }
      throw new Error(`no ${topic} message at or before ${ns} ns`);
    };
    const tf = protoFields((await last("/scene/body_frame"))[4][0]); // translation
    const origin = [tf[1]?.[0] ?? 0, tf[2]?.[0] ?? 0, tf[3]?.[0] ?? 0];
    const cloud = await last("/scene/wake");
    const stride = cloud[4][0], data = Buffer.from(cloud[6]?.[0] ?? []);
    const offset = (cloud[5] ?? []).map(protoFields)
      .find((f) => Buffer.from(f[1][0]).toString() === "gamma")?.[2]?.[0] ?? 0;
    const gamma = [];
    for (let o = 0; o + stride <= data.length; o += stride) gamma.push(data.readDoubleLE(o + offset));
    return { ns, origin, gamma };
  } finally {
    await fd.close();
  }
}

function layout({ origin, gamma }) {
  const abs = gamma.map(Math.abs).sort((a, b) => a - b);
  const g = env("GAMMA", abs.length ? abs[Math.floor(0.9 * (abs.length - 1))] || 1 : 1);
  const [x, , z] = origin;
  return {
    configById: {
      "3D!undulate": {
        cameraState: {
          perspective: true, distance: env("DISTANCE", 3.4), phi: 90, thetaOffset: 0,
          target: [0, 0, 0], targetOffset: [x + env("SHIFT", 1.6), 0, z], targetOrientation: [0, 0, 0, 1],
          fovy: 45, near: 0.01, far: 5000,
        },
        followMode: "follow-pose",
        followTf: "lab",
        scene: { transforms: { showLabel: true, labelSize: 0.08, axisScale: 1, lineWidth: 1 } },
        transforms: {},
        topics: {
          "/scene/body": { visible: true },
          "/scene/wake": { visible: true, pointSize: 4, colorMode: "colormap", colorField: "gamma",
                           colorMap: "turbo", minValue: -g, maxValue: g },
        },
        layers: {
          grid: { visible: true, frameLocked: true, label: "Grid (lab X-Z, 0.5)", instanceId: "grid",
                  layerId: "foxglove.Grid", frameId: "lab", size: 20, divisions: 40, lineWidth: 1,
                  color: "#248eff60", position: [Math.round(x), 0, 0], rotation: [90, 0, 0], order: 1 },
        },
        publish: { type: "point", poseTopic: "/move_base_simple/goal", pointTopic: "/clicked_point",
                   poseEstimateTopic: "/initialpose", poseEstimateXDeviation: 0.5,
                   poseEstimateYDeviation: 0.5, poseEstimateThetaDeviation: 0.26179939 },
        imageMode: {},
      },
    },
    globalVariables: {},
    userNodes: {},
    playbackConfig: { speed: 1.0 },
    layout: "3D!undulate",
  };
}

function serve(layoutJson) {
  const roots = {
    "/react/": path.join(modules, "react"), "/react-dom/": path.join(modules, "react-dom"),
    "/studio-base/": path.join(modules, "@foxglove/studio-base"),
    "/data/": path.dirname(path.resolve(mcap)), "/": site,
  };
  const types = { ".html": "text/html", ".js": "application/javascript", ".wasm": "application/wasm",
    ".json": "application/json", ".png": "image/png" };
  return http.createServer((req, res) => {
    const url = decodeURIComponent(new URL(req.url, "http://x").pathname);
    if (url === "/layout.json") {
      res.writeHead(200, { "Content-Type": "application/json" });
      return res.end(layoutJson);
    }
    const prefix = Object.keys(roots).find((p) => url.startsWith(p));
    const file = path.join(roots[prefix], url.slice(prefix.length));
    if (!file.startsWith(roots[prefix])) { res.writeHead(403); return res.end(); }
    fs.stat(file, (err, st) => {
      if (err || !st.isFile()) { res.writeHead(404); return res.end(); }
      const h = { "Content-Type": types[path.extname(file)] || "application/octet-stream",
        "Accept-Ranges": "bytes", "Cache-Control": "no-store" };
      const m = /^bytes=(\d*)-(\d*)$/.exec(req.headers.range || "");
      let start = 0, end = st.size - 1, code = 200;
      if (m) {
        if (m[1] === "") start = Math.max(0, st.size - Number(m[2]));
        else { start = Number(m[1]); if (m[2] !== "") end = Math.min(end, Number(m[2])); }
        code = 206;
        h["Content-Range"] = `bytes ${start}-${end}/${st.size}`;
      }
      h["Content-Length"] = end - start + 1;
      res.writeHead(code, h);
      if (req.method === "HEAD") return res.end();
      fs.createReadStream(file, { start, end }).pipe(res);
    });
  });
}

(async () => {
  const s = await scene(mcap);
  const layoutJson = process.env.LAYOUT ? fs.readFileSync(process.env.LAYOUT, "utf8") : JSON.stringify(layout(s));
  // RFC 3339 with nanoseconds: the app's `time` parameter.
  const time = new Date(Number(s.ns / 1000000n)).toISOString().slice(0, 19) + "." +
    String(s.ns % 1000000000n).padStart(9, "0") + "Z";
  const server = serve(layoutJson);
  await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
  const base = `http://127.0.0.1:${server.address().port}`;
  const url = `${base}/index.html?layoutId=undulate&ds=remote-file` +
    `&ds.url=${encodeURIComponent(`${base}/data/${encodeURIComponent(path.basename(mcap))}`)}` +
    `&time=${encodeURIComponent(time)}`;
  const [width, height] = (process.env.SIZE || "1600x900").split("x").map(Number);
  const browser = await chromium.launch({
    executablePath: "/usr/bin/chromium", headless: true,
    args: ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"],
  });
  try {
    const page = await browser.newPage({ viewport: { width, height } });
    page.on("console", (m) => {
      if (m.type() === "error" && !m.text().startsWith("Failed to load resource")) // the favicon
        console.error("page: " + m.text().slice(0, 300));
    });
    page.on("pageerror", (e) => console.error("page error: " + e.message));
    console.log(`opening ${path.basename(mcap)} at t = ${Number(s.ns) / 1e9} s, body frame at ` +
      `(${s.origin.map((v) => v.toFixed(3)).join(", ")}), ${s.gamma.length} wake points`);
    await page.goto(url);
    // Loaded: the data source sidebar lists the scene topics.
    await page.getByText("/scene/wake", { exact: true }).first().waitFor({ timeout: 180000 });
    await page.waitForTimeout(env("WAIT", 8) * 1000);
    // Dismiss the first-run hint over the panel's toolbar, and keep the pointer off the scene.
    const hint = page.getByText("Open settings to configure topics and layers.");
    if (await hint.count()) {
      await hint.locator("xpath=..").getByRole("button").first().click().catch(() => {});
    }
    await page.mouse.move(width - 1, height - 1);
    await page.waitForTimeout(1500);
    await page.screenshot({ path: png });
    console.log("wrote " + png);
  } finally {
    await browser.close();
    server.close();
  }
})().catch((e) => { console.error(e); process.exit(1); });
EOF

node "$site/shot.js" "$site" "$cache/node_modules" "$mcap" "$png" "$time_s"
