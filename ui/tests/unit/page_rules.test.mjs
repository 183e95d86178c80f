// What the daemon's Content-Security-Policy and its list of served files allow, checked on the
// UI's source: the pages load only files the daemon serves, run no inline script but their one
// import map, set no inline style or handler; and nothing of a customer is kept in the browser.
import {test} from 'node:test';
import assert from 'node:assert/strict';
import {readFileSync, readdirSync, existsSync} from 'node:fs';
import {join, relative, resolve} from 'node:path';

const kUi = resolve(import.meta.dirname, '../..');
const kPages = {'index.html': '/', 'staff.html': '/staff'};  // each page and where the daemon serves it

// The daemon's allow-list of static files; everything else is 404. three.module.js imports
// three.core.js beside it, so the list holds that too.
const kServed = [
  /^index\.html$/, /^staff\.html$/, /^app\/.+\.js$/, /^styles\/.+\.css$/, /^assets\/.+\.(png|svg|woff2)$/,
  /^node_modules\/three\/build\/three\.(module|core)\.js$/, /^node_modules\/three\/examples\/jsm\/.+\.js$/,
  /^node_modules\/qrcode-generator\/dist\/qrcode\.mjs$/,
];

const read = (path) => readFileSync(join(kUi, path), 'utf8');
const appFiles = (folder = 'app') => readdirSync(join(kUi, folder), {withFileTypes: true}).flatMap((entry) =>
  entry.isDirectory() ? appFiles(join(folder, entry.name)) : entry.name.endsWith('.js') ? [join(folder, entry.name)] : []);

function scripts(html) {
  return [...html.matchAll(/<script\b([^>]*)>([\s\S]*?)<\/script>/g)].map(([, attributes, body]) => ({attributes, body}));
}

function importMap(html) {
  const map = scripts(html).find((s) => /type="importmap"/.test(s.attributes));
  return map ? JSON.parse(map.body).imports : {};
}

// The modules a file imports, as written (static imports and re-exports at a line's start, and
// dynamic imports).
function importsOf(source) {
  const clause = String.raw`(?:\{[^}]*\}|\*(?:\s+as\s+[\w$]+)?|[\w$]+(?:\s*,\s*(?:\{[^}]*\}|\*\s+as\s+[\w$]+))?)`;
  const specifiers = [
    ...source.matchAll(new RegExp(String.raw`^\s*(?:import|export)\s*${clause}\s*from\s*['"]([^'"]+)['"]`, 'gm')),
    ...source.matchAll(/^\s*import\s*['"]([^'"]+)['"]/gm),
    ...source.matchAll(/\bimport\(\s*['"]([^'"]+)['"]\s*\)/g),
  ];
  return specifiers.map((m) => m[1]);
}

// A specifier as the browser resolves it from `base` (a URL path): a page's src or href is a URL;
// a module's import is one when it starts with / or ., or else a name in the page's import map.
function resolveSpecifier(specifier, base, imports, isUrl) {
  if (!isUrl && !/^[./]/.test(specifier)) {
    const key = Object.keys(imports).filter((k) => specifier === k || (k.endsWith('/') && specifier.startsWith(k)))
      .sort((a, b) => b.length - a.length)[0];
    if (!key) return null;
    specifier = imports[key] + specifier.slice(key.length);
  }
  return new URL(specifier, `http://station${base}`).pathname;
}

// Every file a page loads (its scripts, style sheets, and every module they import, transitively),
// as paths under ui/; and what could not be resolved.
function filesOf(page) {
  const html = read(page);
  const imports = importMap(html);
  const base = kPages[page];
  const found = new Set();
  const unresolved = [];
  const queue = [...html.matchAll(/<(?:script|link)\b[^>]*\b(?:src|href)="([^"]+)"/g)].map((m) => ({specifier: m[1], from: base, by: page}));
  while (queue.length) {
    const {specifier, from, by} = queue.shift();
    const path = resolveSpecifier(specifier, from, imports, by === page);
    if (path === null) { unresolved.push(`${by}: '${specifier}'`); continue; }
    const file = path.slice(1);
    if (found.has(file)) continue;
    found.add(file);
    if (!existsSync(join(kUi, file))) { unresolved.push(`${by}: '${specifier}' (${file} does not exist)`); continue; }
    if (/\.(m?js)$/.test(file)) queue.push(...importsOf(read(file)).map((s) => ({specifier: s, from: path, by: file})));
  }
  return {files: [...found], unresolved};
}

for (const page of Object.keys(kPages)) {
  test(`${page} loads only files the daemon serves`, () => {
    const {files, unresolved} = filesOf(page);
    assert.deepEqual(unresolved, []);
    assert.ok(files.some((f) => f.startsWith('app/')), 'no module found: the walk is broken');
    assert.deepEqual(files.filter((f) => !kServed.some((pattern) => pattern.test(f))), []);
  });

  test(`${page}: no inline script but one import map, no inline style or handler`, () => {
    const html = read(page);
    const all = scripts(html);
    assert.ok(all.filter((s) => /type="importmap"/.test(s.attributes)).length <= 1, 'more than one import map');
    for (const {attributes, body} of all)
      if (!/type="importmap"/.test(attributes)) {
        assert.match(attributes, /\bsrc="/, `an inline script: ${attributes}`);
        assert.equal(body.trim(), '', `a script with a src has a body too: ${attributes}`);
      }
    assert.deepEqual(html.match(/<[^>]*\s(on[a-z]+|style)\s*=[^>]*>/g) ?? [], []);
    assert.deepEqual(html.match(/<style\b|javascript:/g) ?? [], []);
  });
}

// What the Content-Security-Policy refuses, or what would keep something of a customer in the
// browser or its download folder.
const kForbidden = [
  [/\beval\s*\(|new\s+Function\s*\(|set(?:Timeout|Interval)\(\s*['"`]/, 'code from a string'],
  [/\.(?:innerHTML|outerHTML)\s*=|insertAdjacentHTML|document\.write/, 'HTML from a string (inline styles and handlers with it)'],
  [/setAttribute\(\s*['"](?:style|on[a-z]+)['"]|\bstyle:\s*['"`]|\.cssText\s*=/, 'an inline style attribute (element.style.x is what is allowed)'],
  [/\b(?:localStorage|sessionStorage|indexedDB|caches)\b|document\.cookie/, 'browser storage'],
  [/createObjectURL|\.download\s*=|['"]download['"]/, 'a download into the kiosk\'s browser'],
];

test('the modules use nothing the Content-Security-Policy refuses, and keep nothing in the browser', () => {
  const problems = [];
  for (const file of appFiles())
    read(file).split('\n').forEach((line, i) => {
      if (/^\s*\/\//.test(line)) return;  // a comment may name what it avoids
      for (const [pattern, what] of kForbidden) if (pattern.test(line)) problems.push(`${relative(kUi, join(kUi, file))}:${i + 1}: ${what}: ${line.trim()}`);
    });
  assert.deepEqual(problems, []);
});

test('the customer\'s page has no way to the staff\'s screen, and the staff\'s page nothing of the customer\'s', () => {
  const customer = read('index.html');
  assert.doesNotMatch(customer, /href="[^"]*staff|(?:id|class|aria-label)="[^"]*(?:operator|staff)|>\s*staff\s*</i);
  assert.ok(!filesOf('index.html').files.some((f) => /operator|staff/.test(f)), 'the customer\'s page loads the operator screen');
  assert.ok(!filesOf('staff.html').files.some((f) => /customer_session|screens\/(?!operator)/.test(f)), 'the staff page loads the customer\'s screens');
});
