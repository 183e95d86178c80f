// Every screen in the operator desk's landscape (the portrait ones come from the other tests),
// with the touch rules checked on each: targets of at least 48 px, no text under 16 px, an
// accessible name on every control.
import {test, before, after} from 'node:test';
import assert from 'node:assert/strict';
import {Daemon, kOperatorToken} from './support/daemon.mjs';
import {launch, openStation, tap} from './support/browser.mjs';
import {onScreen, openOperatorScreen, scanToBody, screenshot} from './support/flow.mjs';

let daemon, browser, station;
before(async () => {
  daemon = new Daemon({shareHost: '127.0.0.1'});
  await daemon.start();
  browser = await launch();
  station = await openStation(browser, daemon.url, {orientation: 'landscape'});
});
after(async () => {
  await browser?.close();
  await daemon?.dispose();
});

// What breaks the touch rules among the visible controls and text of the page.
async function touchProblems(page) {
  return page.evaluate(() => {
    const problems = [];
    const visible = (e) => e.getClientRects().length > 0 && getComputedStyle(e).visibility !== 'hidden';
    for (const e of document.querySelectorAll('button, input, select, [role=radio]')) {
      if (!visible(e)) continue;
      const box = e.getBoundingClientRect();
      const name = e.getAttribute('aria-label') || e.textContent.trim() || e.labels?.[0]?.textContent.trim();
      if (!name) problems.push(`a ${e.tagName.toLowerCase()} without a name`);
      if (e.type !== 'range' && (box.width < 48 || box.height < 48)) problems.push(`'${name}' is ${Math.round(box.width)}x${Math.round(box.height)} px`);
    }
    for (const e of document.querySelectorAll('body *')) {
      if (!visible(e) || ![...e.childNodes].some((n) => n.nodeType === 3 && n.textContent.trim())) continue;
      const size = parseFloat(getComputedStyle(e).fontSize);
      if (size < 16) problems.push(`text '${e.textContent.trim().slice(0, 30)}' at ${size} px`);
    }
    return problems;
  });
}

async function check(page, name) {
  await screenshot(page, `landscape-${name}`);
  assert.deepEqual(await touchProblems(page), [], name);
}

test('welcome, consent and scan', async () => {
  const {page} = station;
  await onScreen(page, 'welcome');
  await check(page, 'welcome');
  await tap(page, page.getByRole('button', {name: 'Start'}));
  await check(page, 'consent');
  assert.match(await page.locator('#retention').innerText(), /24 hours/);
  await tap(page, page.getByRole('button', {name: 'Yes, scan me'}));
  await check(page, 'scan');
  await tap(page, page.getByRole('button', {name: 'Cancel'}));
  await onScreen(page, 'welcome');
});

test('body, dress, sketch and export', async () => {
  const {page} = station;
  await scanToBody(page);
  await check(page, 'body');
  await tap(page, page.getByRole('button', {name: 'Try on garments'}));
  await tap(page, page.getByRole('button', {name: 'Put on tight trousers'}));
  await page.waitForFunction(() => window.scanstation.wardrobe.worn.length === 1, null, {timeout: 30000});
  await tap(page, page.getByRole('button', {name: 'Show mesh'}));
  await check(page, 'dress-mesh');
  await tap(page, page.getByRole('button', {name: 'Show points'}));
  await tap(page, page.getByRole('button', {name: 'Side view'}));
  await check(page, 'dress-points-side');
  await tap(page, page.getByRole('button', {name: 'Show surface'}));
  await tap(page, page.getByRole('button', {name: 'Sketch a garment'}));
  await check(page, 'sketch');
  await tap(page, page.getByRole('button', {name: 'Done'}));
  await tap(page, page.getByRole('button', {name: 'Done'}));
  await tap(page, page.getByRole('button', {name: 'Save or delete'}));
  await check(page, 'export');
  await tap(page, page.getByRole('button', {name: 'Get them on my phone (QR code)'}));
  await page.getByRole('img', {name: 'QR code of the download link for your phone'}).waitFor();
  await check(page, 'export-qr');
  await tap(page, page.getByRole('button', {name: 'Close'}));
});

test('the operator screen needs the token and shows the rig', async () => {
  const {page} = station;
  await openOperatorScreen(page, 'not-the-token-at-all');
  await page.waitForFunction(() => document.querySelector('#operator-error').textContent.includes('not the operator'));
  await page.getByLabel('Operator token').fill(kOperatorToken);
  await tap(page, page.getByRole('button', {name: 'Open'}));
  await page.waitForSelector('#operator-panel:not([hidden])');
  await page.waitForFunction(() => document.querySelectorAll('#op-heads tr').length === 12);
  assert.match(await page.locator('#op-interlock').innerText(), /closed/);
  assert.ok((await page.locator('#op-scans tr').count()) >= 1, 'the customer scan of the other test is listed');
  await check(page, 'operator');
  await tap(page, page.getByRole('button', {name: 'Test scan'}));
  await page.waitForFunction(() => document.querySelector('#op-message').textContent.includes('started'));
  await tap(page, page.getByRole('button', {name: 'Close'}));
  await onScreen(page, 'export');
});

test('a screen left alone warns, then goes back to the welcome screen', async () => {
  const {page} = await openStation(browser, daemon.url, {orientation: 'landscape', query: '?idle=4'});
  await tap(page, page.getByRole('button', {name: 'Start'}));
  await onScreen(page, 'consent');
  await page.waitForSelector('#idle-warning[open]', {timeout: 5000});
  await check(page, 'idle-warning');
  await tap(page, page.getByRole('button', {name: 'I\'m still here'}));
  assert.ok(!(await page.locator('#idle-warning').evaluate((d) => d.open)));
  await onScreen(page, 'welcome', 8000);
  await page.context().close();
});
