// Validates one glTF or glb file with the Khronos glTF validator and prints its report (JSON)
// on stdout: node validate.mjs FILE. Exits 0 when the report could be made (whatever it says),
// 2 when it could not (no such file, not installed: run `npm ci` here).
import { readFile } from 'node:fs/promises';
import { basename } from 'node:path';
import validator from 'gltf-validator';

const file = process.argv[2];
if (!file) {
  console.error('usage: node validate.mjs FILE.glb');
  process.exit(2);
}
try {
  const bytes = new Uint8Array(await readFile(file));
  const report = await validator.validateBytes(bytes, { uri: basename(file), maxIssues: 100 });
  process.stdout.write(JSON.stringify(report, null, 2) + '\n');
} catch (error) {
  console.error(`validate.mjs: ${file}: ${error.message ?? error}`);
  process.exit(2);
}
