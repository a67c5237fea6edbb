// node bundle.mjs OUT.js: viewer.js with the parts of three.js it uses, as one minified
// script for report.html to inline (the build runs this; see CMakeLists.txt).
import { buildSync } from 'esbuild';
import { fileURLToPath } from 'node:url';

buildSync({
  entryPoints: [fileURLToPath(new URL('viewer.js', import.meta.url))],
  bundle: true,
  minify: true,
  format: 'iife',
  target: 'es2020',
  outfile: process.argv[2],
  logLevel: 'warning',
});
