// The whole customer flow in the booth's portrait panel, by touch and pen, against the real
// daemon on the simulated rig: consent, scan (followed on the scan's own event stream), the body
// and its measurements, a pattern garment with its hem dragged, a sketched skirt from finger
// strokes, a control point dragged, no file saved on the kiosk: the QR code of a download link
// read and followed as a phone would and the scene it gives validated, the data deleted. Prints
// the figures the issue asks for.
import {test, before, after} from 'node:test';
import assert from 'node:assert/strict';
import {existsSync, writeFileSync} from 'node:fs';
import {execFileSync} from 'node:child_process';
import {join, resolve} from 'node:path';
import {Daemon} from './support/daemon.mjs';
import {launch, openStation, tap, drag, pinch} from './support/browser.mjs';
import {inspectScreenshot, readQrCode} from './support/pixels.mjs';
import {skirtStrokes} from './support/finger_sketch.mjs';
import {onScreen, scanToBody, stage, customer, apiGet, screenshot, assertStageNotBlank, browserStorage, kNothingStored} from './support/flow.mjs';

const kValidator = resolve(import.meta.dirname, '../../../tools/gltf-validator/validate.mjs');

let daemon, browser, station;
before(async () => {
  daemon = new Daemon({shareLinks: true});
  await daemon.start();
  browser = await launch();
  station = await openStation(browser, daemon.url);
});
after(async () => {
  await browser?.close();
  await daemon?.dispose();
});

const figures = {};
after(() => console.log(`figures: ${JSON.stringify(figures)}`));

test('page load to the first interactive screen', async () => {
  figures.loadToInteractiveMs = Math.round(await station.page.evaluate(() => window.scanstation.figures.readyMs));
  await onScreen(station.page, 'welcome');
  await screenshot(station.page, 'portrait-welcome');
});

test('consent, scan (followed on the scan\'s own stream, with its token), and the body with its measurements', async () => {
  const {page} = station;
  const streams = [];
  page.on('request', async (request) => {
    if (/\/events$/.test(new URL(request.url()).pathname)) streams.push([new URL(request.url()).pathname, (await request.allHeaders()).authorization]);
  });
  await scanToBody(page, 'portrait');
  const {id, token} = await customer(page);
  assert.deepEqual(streams.filter(([path]) => path !== '/api/v1/events'), [[`/api/v1/scans/${id}/events`, `Bearer ${token}`]]);
  const rows = await page.locator('#measurements tr').allInnerTexts();
  assert.ok(rows.some((r) => /^Height\s+1[5-9]\d\.\d cm$/.test(r)), rows.join(' | '));
  assert.ok(rows.some((r) => /^Waist\s+\d+\.\d cm$/.test(r)), rows.join(' | '));
  await assertStageNotBlank(page, inspectScreenshot, 'portrait-body');
});

test('one finger orbits, two fingers pinch-zoom, reset returns to the front', async () => {
  const {page, cdp} = station;
  const {box} = await stage(page);
  const cx = box.x + box.width / 2, cy = box.y + box.height / 2;
  const before = await page.evaluate(() => window.scanstation.viewer.frames);
  const started = Date.now();
  const path = Array.from({length: 121}, (_, i) => [cx - 200 + (400 * i) / 120, cy]);
  await drag(cdp, path, {stepMs: 0});
  const frames = (await page.evaluate(() => window.scanstation.viewer.frames)) - before;
  figures.orbitFps = +(frames / ((Date.now() - started) / 1000)).toFixed(1);
  assert.ok(frames > 10, `only ${frames} frames while orbiting`);
  await screenshot(page, 'portrait-body-orbited');
  const head = async () => (await stage(page)).toPage([[0, 1700]]);
  await tap(page, page.getByRole('button', {name: 'Reset view'}));
  const [[, headBefore]] = await head();
  await pinch(cdp, [cx, cy], 60, 240);
  const [[, headAfter]] = await head();
  assert.ok(Math.abs(headAfter - cy) > Math.abs(headBefore - cy) * 1.2, `pinch did not zoom: head at ${headBefore} then ${headAfter}`);
  await tap(page, page.getByRole('button', {name: 'Reset view'}));
});

test('a pattern garment put on, its hem dragged on the body', async () => {
  const {page, cdp} = station;
  await tap(page, page.getByRole('button', {name: 'Try on garments'}));
  await onScreen(page, 'dress');
  await tap(page, page.getByRole('button', {name: 'Put on t shirt'}));
  await page.waitForSelector('#worn li strong');
  await tap(page, page.getByRole('button', {name: 'Lengths of the t shirt'}));
  const {id, token} = await customer(page);
  const [shirt] = (await apiGet(daemon.url, `/api/v1/scans/${id}/garments`, token)).body.garments;
  const hem = shirt.params.hem;
  const extent = await page.evaluate((y) => window.scanstation.viewer.partExtentAt('torso', y) ?? window.scanstation.viewer.partExtentAt('left_leg', y), hem);
  const [[x, y], [, lower]] = await (await stage(page)).toPage([[(extent[0] + extent[1]) / 2, hem], [0, hem - 80]]);
  await screenshot(page, 'portrait-dress-lengths');
  await drag(cdp, Array.from({length: 20}, (_, i) => [x, y + ((lower - y) * i) / 19]));
  await page.waitForFunction(() => document.querySelector('#stage-hint').textContent === '');
  const changed = (await apiGet(daemon.url, `/api/v1/scans/${id}/garments/${shirt.id}`, token)).body;
  assert.equal(changed.revision, 2);
  assert.ok(Math.abs(changed.params.hem - (hem - 80)) < 6, `hem at ${changed.params.hem}, dragged to ${hem - 80}`);
  // A colour tapped is the garment's, in the daemon too (its exported scene has it).
  await tap(page, page.getByRole('button', {name: 'Colour #d45087'}));
  await page.waitForFunction(() => window.scanstation.wardrobe.worn[0]?.colour === '#d45087');
  const coloured = (await apiGet(daemon.url, `/api/v1/scans/${id}/garments/${shirt.id}`, token)).body;
  assert.equal(coloured.colour, '#d45087');
  assert.equal(coloured.revision, changed.revision + 1, 'a colour is one new revision');
  assert.equal(coloured.params.hem, changed.params.hem, 'the hem as it was');
  await screenshot(page, 'portrait-dress');
  await tap(page, page.getByRole('button', {name: 'Take off the t shirt'}));
  await page.waitForFunction(() => window.scanstation.wardrobe.worn.length === 0);
});

let skirt = null;
test('a skirt sketched with a finger (and its hem with a pen), previewed then refined', async () => {
  const {page, cdp} = station;
  await tap(page, page.getByRole('button', {name: 'Sketch a garment'}));
  await onScreen(page, 'sketch');
  const {id, token} = await customer(page);
  const m = (await apiGet(daemon.url, `/api/v1/scans/${id}/measurements`, token)).body;
  const waistY = m.girths.waist.plane.point[1], hipY = m.girths.hip.plane.point[1];
  const body = await page.evaluate(({waistY, hipY}) => {
    const v = window.scanstation.viewer;
    return {waist: v.partExtentAt('torso', waistY), hip: v.partExtentAt('torso', hipY)};
  }, {waistY, hipY});
  const strokes = skirtStrokes({waistY, hipY, hemY: hipY - 0.2 * m.stature.value,
                                waistHalf: (body.waist[1] - body.waist[0]) / 2, hipHalf: (body.hip[1] - body.hip[0]) / 2,
                                centreX: (body.hip[0] + body.hip[1]) / 2});
  const {toPage} = await stage(page);
  for (const [i, stroke] of strokes.entries())
    await drag(cdp, await toPage(stroke), {pointerType: i === strokes.length - 1 ? 'pen' : 'touch'});
  await page.waitForSelector('body[data-sketch-garment="refined"][data-sketch-busy="false"]', {timeout: 30000})
    .catch(async (error) => { throw new Error(`no refined skirt: '${await page.locator('#sketch-message').innerText()}' (${error.message})`); });
  const latencies = await page.evaluate(() => window.scanstation.figures.strokeToPreview);
  assert.ok(latencies.length >= 1, 'no stroke was followed by a preview');
  figures.strokeToPreview = latencies.map((l) => Object.fromEntries(Object.entries(l).map(([k, v]) => [k, Math.round(v)])));
  // The hem came from the pen: its pressure is kept; the fingers' strokes carry none.
  const pressures = await page.evaluate(() => window.scanstation.sketch.history.strokes().map((s) => s.pressure[1]));
  assert.deepEqual(pressures.map((p) => Math.abs(p - 0.6) < 0.01), [false, false, false, false, true], pressures.join());
  skirt = await page.evaluate(() => window.scanstation.wardrobe.top);
  assert.equal(skirt.pattern, 'sketched_skirt');
  assert.equal(skirt.params.density, 2);
  // The garment is where it was drawn: between the hips and the hem, at the body's middle, the
  // picture shows the skirt's colour, not the body's.
  await page.evaluate((gid) => window.scanstation.wardrobe.setColour(gid, '#00c000'), skirt.id);
  const png = await screenshot(page, 'portrait-sketch');
  const probe = await toPage([[(body.hip[0] + body.hip[1]) / 2, hipY - 0.1 * m.stature.value]]);
  const {colours: [[r, g, b]]} = await inspectScreenshot(page, png, {region: {x: 0, y: 0, width: 1, height: 1}, points: probe});
  assert.ok(g > r + 30 && g > b + 30, `at the skirt's middle the screen is rgb(${r}, ${g}, ${b}), not the skirt's green`);
});

test('a control point dragged: the garment follows, and only that part of the outline moves', async () => {
  const {page, cdp} = station;
  const outline = skirt.sketch;
  const c = outline.curves.findIndex((curve) => curve.segment === 'trunk' && curve.role === 'low_side');
  assert.ok(c >= 0, 'the skirt has no left side');
  const controls = outline.curves[c].controls;
  const k = Math.floor(controls.length / 2);  // halfway down the side, where a bulge shows
  const {toPage} = await stage(page);
  const [[x, y]] = await toPage([controls[k]]);
  const [[x2]] = await toPage([[controls[k][0] - 40, controls[k][1]]]);
  // Where the bulge will be: outside the garment now, so not its green.
  const [probe] = await toPage([[controls[k][0] - 25, controls[k][1]]]);
  // The 3D view's colour there, with the outline's drawing over it set aside for the picture.
  const green = async () => {
    await page.evaluate(() => { document.querySelector('#sketch-layer').style.visibility = 'hidden'; });
    const png = await page.screenshot();
    await page.evaluate(() => { document.querySelector('#sketch-layer').style.visibility = ''; });
    const {colours: [[r, g, b]]} = await inspectScreenshot(page, png, {region: {x: 0, y: 0, width: 1, height: 1}, points: [probe]});
    return g > r + 30 && g > b + 30;
  };
  assert.equal(await green(), false, 'the garment is already where the point is to be dragged');
  await tap(page, page.getByRole('radio', {name: 'Move points'}));
  await drag(cdp, Array.from({length: 16}, (_, i) => [x + ((x2 - x) * i) / 15, y]), {stepMs: 16});
  await page.waitForFunction((rev) => window.scanstation.wardrobe.top.revision > rev &&
    document.body.dataset.sketchGarment === 'refined' && document.body.dataset.sketchBusy === 'false', skirt.revision);
  const moved = await page.evaluate(() => window.scanstation.wardrobe.top);
  const after = moved.sketch.curves[c].controls;
  assert.ok(Math.abs(after[k][0] - (controls[k][0] - 40)) < 4, `the control is at x ${after[k][0]}, dragged to ${controls[k][0] - 40}`);
  after.forEach((p, i) => { if (i !== k) assert.deepEqual(p, controls[i], `control ${i} moved too`); });
  assert.equal(await green(), true, 'the garment did not follow the dragged point');
  await screenshot(page, 'portrait-sketch-edited');
  // Undo puts it back.
  await tap(page, page.getByRole('button', {name: 'Undo'}));
  await page.waitForFunction(({c, k, x0}) => Math.abs(window.scanstation.wardrobe.top.sketch.curves[c].controls[k][0] - x0) < 0.5 &&
    document.body.dataset.sketchBusy === 'false', {c, k, x0: controls[k][0]});
  await tap(page, page.getByRole('button', {name: 'Done'}));
  await onScreen(page, 'dress');
});

test('nothing is saved on the kiosk: the scene goes to the phone by a QR code, and validates; "Delete my data" removes the scan at once', async () => {
  const {page} = station;
  await tap(page, page.getByRole('button', {name: 'Done'}));
  await onScreen(page, 'body');
  await tap(page, page.getByRole('button', {name: 'Save or delete'}));
  await onScreen(page, 'export');
  await screenshot(page, 'portrait-export');
  assert.equal(await page.getByRole('button', {name: /download/i}).count(), 0, 'the kiosk still offers downloads');

  // On the phone: the QR code read off the screen as a camera reads it, and followed.
  await tap(page, page.getByRole('button', {name: 'Get them on my phone (QR code)'}));
  const code = page.getByRole('img', {name: 'QR code of the download link for your phone'});
  await code.waitFor();
  await screenshot(page, 'portrait-export-qr');
  const url = await readQrCode(page, await code.screenshot());
  assert.match(url ?? 'no QR code read', /^https?:\/\/127\.0\.0\.1(:\d+)?\/share\/[0-9a-f]{32}$/);
  assert.equal(url, await page.locator('.share-url').innerText());
  await tap(page, page.getByRole('button', {name: 'Close'}));
  const phone = await browser.newContext({viewport: {width: 390, height: 844}, deviceScaleFactor: 2, isMobile: true, hasTouch: true,
                                          ignoreHTTPSErrors: true});
  const phonePage = await phone.newPage();
  assert.equal((await phonePage.goto(url)).status(), 200);
  assert.equal(await phonePage.getByRole('link').count(), 4);
  assert.match(await phonePage.getByRole('link', {name: /Your body and garments in 3D/}).getAttribute('href'), /^\/share\/[0-9a-f]{32}\/scene\.glb$/);
  await screenshot(phonePage, 'phone-share-page');
  const shared = join(daemon.folder, 'shared-scene.glb');
  writeFileSync(shared, await (await phone.request.get(`${url}/scene.glb`)).body());
  const report = JSON.parse(execFileSync(process.execPath, [kValidator, shared], {encoding: 'utf8'}));
  assert.equal(report.issues.numErrors, 0, JSON.stringify(report.issues.messages.slice(0, 5)));
  // The body's seven parts and the skirt, each a draw call of its own.
  assert.ok(report.info.drawCallCount >= 8, `the scene holds ${report.info.drawCallCount} primitives, not the body and the skirt`);

  const {id, token} = await customer(page);
  await tap(page, page.getByRole('button', {name: 'Delete my data'}));
  await onScreen(page, 'welcome');
  assert.equal((await phone.request.get(url)).status(), 404, 'the download link outlived its scan');
  await phone.close();
  const gone = await apiGet(daemon.url, `/api/v1/scans/${id}`, token);
  assert.ok(gone.status === 404 || gone.status === 401, `the deleted scan answers ${gone.status}`);
  assert.ok(!existsSync(join(daemon.folder, 'data', 'scans', id)), 'the scan\'s folder is still on disk');
  assert.deepEqual(await customer(page), {id: null, token: null});
  assert.deepEqual(await browserStorage(page), kNothingStored);
});

test('no script error on the page', () => assert.deepEqual(station.errors, []));
