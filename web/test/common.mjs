// What the browser tests (player_test.mjs, stream_test.mjs) share: their options, the
// pass/fail tally, a temporary directory, running the t3dv tools, the C decoder's digest of a
// frame, and headless Chromium.
import { execFileSync } from 'node:child_process';
import { mkdtempSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';

/**
 * Parses `--key value` pairs; exits with status 2 naming the first of `required` missing.
 * @param {string} script the test's file name, for the message
 * @param {string[]} required
 * @returns {Record<string, string>}
 */
export function parseOptions(script, required = ['web', 'deps', 't3dv', 'c-decode', 'source']) {
  const opt = {};
  for (let i = 2; i < process.argv.length; i += 2) {
    opt[process.argv[i].slice(2)] = process.argv[i + 1];
  }
  for (const k of required) {
    if (!opt[k]) {
      console.error(`${script}: --${k} missing`);
      process.exit(2);
    }
  }
  return opt;
}

/** The checks' tally: check(ok, what) prints one line; finish() prints the verdict and exits. */
export function tally() {
  const t0 = Date.now();
  let failures = 0;
  return {
    check(ok, what) {
      console.log(`${ok ? 'ok  ' : 'FAIL'}  ${what}`);
      if (!ok) failures++;
    },
    elapsed: () => `${((Date.now() - t0) / 1000).toFixed(1)} s`,
    finish() {
      console.log(`${failures ? 'FAILED' : 'passed'} (${((Date.now() - t0) / 1000).toFixed(1)} s)`);
      process.exit(failures ? 1 : 0);
    },
  };
}

/** A new temporary directory named after `tag`. */
export const makeTemp = (tag) => mkdtempSync(join(tmpdir(), `t3dv-${tag}-`));

/** Runs a program; its stdout (a Buffer), stderr passed through; throws when it fails. */
export const run = (cmd, args) => execFileSync(cmd, args, { stdio: ['ignore', 'pipe', 'inherit'] });

/**
 * The canonical geometry digest (spec/conformance.md 2.1) of `frame` of `file` as the C
 * decoder (t3dv_c_decode) gives it, through the conformance suite's own PLY reader.
 * @param {Record<string, string>} opt the test's options (c-decode, source)
 * @param {string} file
 * @param {number} frame
 * @param {number|null} [skim]
 * @returns {string}
 */
export function nativeDigest(opt, file, frame, skim = null) {
  const ply = `${file}.native_${frame}_${skim}.ply`;
  run(opt['c-decode'], [file, String(frame), ply,
                        ...(skim === null ? [] : ['--skim', String(skim)])]);
  const py = 'import sys; sys.path.insert(0, sys.argv[1]); import canon; ' +
             'print(canon.ply_digests(sys.argv[2])[0])';
  return run('/usr/bin/python3', ['-c', py, join(opt.source, 'conformance/lib'), ply])
    .toString().trim();
}

/**
 * Headless Chromium (T3DV_CHROMIUM or Debian's /usr/bin/chromium) with WebGL2 on SwiftShader,
 * through the puppeteer-core installed in `deps` (build/<preset>/web-deps).
 * @param {string} deps
 * @param {string[]} [extraArgs]
 */
export function launchBrowser(deps, extraArgs = []) {
  const puppeteer = createRequire(resolve(deps, 'package.json'))('puppeteer-core');
  return puppeteer.launch({
    executablePath: process.env.T3DV_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--headless=new', '--use-angle=swiftshader',
           '--enable-unsafe-swiftshader', ...extraArgs],
  });
}
