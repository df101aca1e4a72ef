// The README's picture of the viewer: a page opened in Debian's chromium (headless, SwiftShader's
// WebGL2) from a fixed view, saved as PNG.
//   node tests/viewer/picture.mjs PAGE.html OUT.png [base index] [mode] [N]
import path from 'node:path';
import puppeteer from 'puppeteer-core';

const [page, out, base = '0', mode = 'side', N = '4'] = process.argv.slice(2);
const browser = await puppeteer.launch({
  executablePath: process.env.PNSIMP_CHROMIUM || '/usr/bin/chromium', headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
try {
  const tab = await browser.newPage();
  await tab.setViewport({ width: 1000, height: 560 });
  await tab.goto('file://' + path.resolve(page), { waitUntil: 'load' });
  await tab.waitForSelector('body[data-ready="1"]', { timeout: 30000 });
  await tab.evaluate((b, m, n) => window.pnsimpView.setView({ base: Number(b), mode: m, N: Number(n), yaw: 2.2, pitch: 0.35, distance: 1.25 }), base, mode, N);
  await tab.screenshot({ path: out });
} finally {
  await browser.close();
}
