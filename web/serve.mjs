#!/usr/bin/env node
// A static file server on 127.0.0.1 for the player and its tests.
//
//   node web/serve.mjs ROOT [FILE.t3dv | DIR] [--port N] [--rate BYTES_PER_S]
//
// Serves ROOT (build/<preset>/web) at / and the file's directory (or DIR) at /data/, and prints
// the URL to open (the player on FILE when given). Port 8000 by default (0: any free one).
// --rate throttles the bodies of /data/ files; the tests count the bytes sent per path.
import { createReadStream, statSync } from 'node:fs';
import { createServer } from 'node:http';
import { basename, dirname, extname, join, normalize, resolve, sep } from 'node:path';
import { pathToFileURL } from 'node:url';

const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript', '.mjs': 'text/javascript',
  '.cjs': 'text/javascript', '.css': 'text/css', '.wasm': 'application/wasm',
  '.json': 'application/json', '.png': 'image/png', '.t3dv': 'application/octet-stream',
};

// Cross-origin isolation (`isolated`): the page gets fine timers (5 µs instead of 100 µs) and
// performance.measureUserAgentSpecificMemory; bench/web_bench.mjs uses it.
const ISOLATION = { 'cross-origin-opener-policy': 'same-origin',
                    'cross-origin-embedder-policy': 'require-corp' };

/**
 * Starts the server (`rate`: bytes per second for /data/ files, 0 unthrottled; `isolated`:
 * cross-origin isolation headers). Resolves to
 * {url, close(), sent: Map<path, bytes>, setRate(r)}.
 * @param {{root: string, data?: string, port?: number, rate?: number, isolated?: boolean}} o
 */
export function startServer(o) {
  const root = resolve(o.root);
  const data = o.data ? resolve(o.data) : null;
  let rate = o.rate || 0;
  const sent = new Map();
  const server = createServer((req, res) => {
    const url = new URL(req.url, 'http://x');
    let path = decodeURIComponent(url.pathname);
    let base = root;
    let throttle = 0;
    if (path.startsWith('/data/') && data) {
      throttle = rate;
      base = data;
      path = path.slice(5);
    }
    if (path.endsWith('/')) path += 'index.html';
    const file = normalize(join(base, path));
    if (file !== base && !file.startsWith(base + sep)) {
      res.writeHead(403).end('forbidden');
      return;
    }
    let st;
    try {
      st = statSync(file);
    } catch {
      res.writeHead(404, { 'content-type': 'text/plain' }).end('not found');
      return;
    }
    if (!st.isFile()) {
      res.writeHead(404).end('not found');
      return;
    }
    res.writeHead(200, { 'content-type': TYPES[extname(file)] || 'application/octet-stream',
                         'content-length': st.size, 'cache-control': 'no-store',
                         ...(o.isolated ? ISOLATION : {}) });
    const key = url.pathname;
    sent.set(key, 0);
    const stream = createReadStream(file, { highWaterMark: throttle ? Math.max(1024, Math.floor(throttle / 20)) : 65536 });
    if (!throttle) {
      stream.on('data', (c) => sent.set(key, sent.get(key) + c.length));
      stream.pipe(res);
      return;
    }
    // Throttled: one chunk per 50 ms.
    stream.on('data', (c) => {
      stream.pause();
      res.write(c, () => {
        sent.set(key, sent.get(key) + c.length);
        setTimeout(() => stream.resume(), 50);
      });
    });
    stream.on('end', () => res.end());
    res.on('close', () => stream.destroy());
  });
  return new Promise((ok) => {
    server.listen(o.port || 0, '127.0.0.1', () => {
      const { port } = server.address();
      ok({ url: `http://127.0.0.1:${port}/`, sent, setRate: (r) => { rate = r; },
           close: () => new Promise((done) => { server.closeAllConnections(); server.close(done); }) });
    });
  });
}

if (import.meta.url === pathToFileURL(process.argv[1]).href) {
  const use = 'usage: serve.mjs ROOT [FILE.t3dv | DIR] [--port N] [--rate BYTES_PER_S]';
  const a = process.argv.slice(2);
  const o = { port: 8000 };
  let file = null;
  for (let i = 0; i < a.length; ++i) {
    if (a[i] === '--port') o.port = Number(a[++i]);
    else if (a[i] === '--rate') o.rate = Number(a[++i]);
    else if (a[i].startsWith('--')) o.bad = true;
    else if (!o.root) o.root = a[i];
    else if (!o.data) {
      const st = statSync(a[i], { throwIfNoEntry: false });
      if (!st) {
        console.error(`serve.mjs: ${a[i]}: no such file or directory`);
        process.exit(1);
      }
      if (st.isDirectory()) o.data = a[i];
      else {
        o.data = dirname(resolve(a[i]));
        file = basename(a[i]);
      }
    } else o.bad = true;
  }
  if (!o.root || o.bad || !Number.isInteger(o.port)) {
    console.error(use);
    process.exit(2);
  }
  const s = await startServer(o);
  console.log(file ? `${s.url}index.html?src=/data/${encodeURIComponent(file)}` : s.url);
}
