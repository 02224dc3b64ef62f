// ESLint for the web parts and bench/web_bench.mjs (ctest web.lint, tests/web.cmake): names that are not declared,
// unused ones, and a few other mistakes no browser test reaches until the line runs. Only
// ESLint's own rules (no plugins, no shareable configs), so the config needs nothing beside
// the pinned eslint in build/<preset>/web-deps. The globals are listed here rather than taken
// from the `globals` package, for the same reason.
const shared = ['console', 'URL', 'URLSearchParams', 'TextDecoder', 'TextEncoder', 'setTimeout',
  'clearTimeout', 'setInterval', 'clearInterval', 'performance', 'WebAssembly', 'fetch',
  'Response', 'AbortController', 'queueMicrotask', 'structuredClone', 'MessageChannel',
  'ReadableStream', 'crypto'];
const browser = ['window', 'document', 'location', 'navigator', 'Worker', 'requestAnimationFrame',
  'cancelAnimationFrame', 'Blob', 'File', 'FileReader', 'Image', 'ImageBitmap',
  'createImageBitmap', 'HTMLCanvasElement', 'OffscreenCanvas', 'PerformanceObserver',
  'crossOriginIsolated'];
const worker = ['self', 'postMessage', 'importScripts'];
const node = ['process', 'Buffer'];
const asGlobals = (names) => Object.fromEntries(names.map((n) => [n, 'readonly']));

const rules = {
  'no-undef': 'error',
  'no-unused-vars': ['error', { args: 'none', caughtErrors: 'none' }],
  'no-redeclare': 'error',
  'no-const-assign': 'error',
  'no-dupe-keys': 'error',
  'no-dupe-args': 'error',
  'no-duplicate-case': 'error',
  'no-unreachable': 'error',
  'no-self-assign': 'error',
  'no-unsafe-finally': 'error',
  'use-isnan': 'error',
  'valid-typeof': 'error',
};

export default [
  {
    linterOptions: { reportUnusedDisableDirectives: 'off' },  // t3dv.js names other linters'
  },
  {
    files: ['web/player/**/*.js', 'web/t3dv.js'],
    languageOptions: {
      ecmaVersion: 2022, sourceType: 'module',
      globals: asGlobals([...shared, ...browser, ...worker, ...node]),
    },
    rules,
  },
  {
    files: ['web/**/*.mjs', 'bench/**/*.mjs'],
    // Node scripts; the functions they hand to puppeteer's page.evaluate run in the page.
    languageOptions: {
      ecmaVersion: 2022, sourceType: 'module',
      globals: asGlobals([...shared, ...browser, ...node]),
    },
    rules,
  },
];
