// Bundles the live view: node build.mjs NODE_MODULES OUT_DIR
// (the build runs it with the node_modules `npm ci` made in the build tree).
import { createRequire } from 'node:module';
import { copyFileSync, mkdirSync, rmSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const modules = path.resolve(process.argv[2] ?? path.join(here, 'node_modules'));
const out = path.resolve(process.argv[3] ?? path.join(here, 'dist'));
const esbuild = createRequire(path.join(modules, 'noop.js'))('esbuild');

rmSync(out, { recursive: true, force: true });
mkdirSync(path.join(out, 'assets'), { recursive: true });
copyFileSync(path.join(here, 'src', 'index.html'), path.join(out, 'index.html'));
await esbuild.build({
  entryPoints: [path.join(here, 'src', 'main.js')],
  bundle: true,
  minify: true,
  // The 3-D view (three.js) is its own chunk, loaded when it is opened.
  splitting: true,
  format: 'esm',
  target: ['chrome100', 'firefox100', 'safari15'],
  outdir: path.join(out, 'assets'),
  entryNames: '[name]',
  chunkNames: 'chunk-[hash]',
  nodePaths: [modules],
  legalComments: 'linked',
  logLevel: 'warning',
});
