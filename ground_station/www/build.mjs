// `npm run build`: copies the front-end libraries' dist files from node_modules into
// vendor/, the only place the page loads them from (no CDN, no bundler: the page is plain
// ES modules). Fails when a file is missing, so a bad `npm ci` is caught at setup time.
import { copyFileSync, mkdirSync, rmSync, statSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const vendor = join(here, 'vendor');
const files = [
  ['uplot/dist/uPlot.esm.js', 'uPlot.esm.js'],
  ['uplot/dist/uPlot.min.css', 'uPlot.min.css'],
  ['uplot/LICENSE', 'uPlot.LICENSE'],
];

rmSync(vendor, { recursive: true, force: true });
mkdirSync(vendor, { recursive: true });
for (const [from, to] of files) {
  const src = join(here, 'node_modules', from);
  statSync(src); // throws (exit 1) with the path when the package is not installed
  copyFileSync(src, join(vendor, to));
}
