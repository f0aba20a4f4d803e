// Validates a .glb / .gltf file with the Khronos glTF validator (npm package gltf-validator,
// in the repository's node_modules, installed by `make deps`). Prints the issue counts and the errors;
// exits 0 when the file has no errors, 1 when it has, 2 on usage or set-up problems.
import { readFile } from 'node:fs/promises';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, 'package.json'));

const file = process.argv[2];
if (!file) {
  console.error('usage: node validate_gltf.mjs FILE.glb');
  process.exit(2);
}

let validator;
try {
  validator = require('gltf-validator');
} catch (e) {
  console.error(`gltf-validator is not installed in ${path.dirname(here)}/node_modules (run make deps)`);
  process.exit(2);
}

const dir = path.dirname(path.resolve(file));
try {
  const bytes = new Uint8Array(await readFile(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 100,
    externalResourceFunction: (uri) =>
      readFile(path.resolve(dir, decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
  });
  const issues = report.issues;
  console.log(`${file}: numErrors=${issues.numErrors} numWarnings=${issues.numWarnings} ` +
              `numInfos=${issues.numInfos} numHints=${issues.numHints}`);
  for (const m of issues.messages) {
    if (m.severity <= 1) {
      console.log(`  ${m.severity === 0 ? 'error' : 'warning'} ${m.code}: ${m.message} (${m.pointer ?? ''})`);
    }
  }
  process.exit(issues.numErrors > 0 ? 1 : 0);
} catch (e) {
  console.error(`${file}: validation failed: ${e}`);
  process.exit(2);
}
