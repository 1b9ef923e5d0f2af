// Bundles the studio page: node web/build.mjs OUTDIR
// -> OUTDIR/app.js (web/src/main.js and three.js, minified), OUTDIR/index.html, OUTDIR/app.css.
// Offline once web/node_modules exists (npm ci in web/).
import { build } from 'esbuild';
import { copyFileSync, mkdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const out = process.argv[2];
if (!out) {
  console.error('usage: node web/build.mjs OUTDIR');
  process.exit(2);
}
const outdir = resolve(out);
mkdirSync(outdir, { recursive: true });

try {
  await build({
    entryPoints: [join(here, 'src', 'main.js')],
    outfile: join(outdir, 'app.js'),
    absWorkingDir: here,
    bundle: true,
    minify: true,
    sourcemap: false,
    target: 'es2020',
    format: 'iife',
    legalComments: 'none',
    logLevel: 'warning',
  });
} catch {
  process.exit(1); // esbuild has printed the errors
}
for (const file of ['index.html', 'app.css']) copyFileSync(join(here, file), join(outdir, file));
console.log(`manikin studio page -> ${outdir}/{index.html,app.js,app.css}`);
