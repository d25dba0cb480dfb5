// Validates glTF files with the Khronos glTF validator; fails on any error or warning.
// Usage: node validate.js VALIDATOR_DIR FILE.glb...  (VALIDATOR_DIR: the npm gltf-validator
// package, installed by .ci/setup.sh into build/npm/node_modules/gltf-validator).
'use strict';
const fs = require('fs');

let validator;
try {
  validator = require(require('path').resolve(process.argv[2]));
} catch (e) {
  console.error(`no glTF validator at ${process.argv[2]} (run .ci/setup.sh): ${e.message}`);
  process.exit(1);
}
const files = process.argv.slice(3);
if (files.length === 0) {
  console.error('usage: node validate.js VALIDATOR_DIR FILE.glb...');
  process.exit(1);
}

(async () => {
  let failed = false;
  for (const file of files) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)),
                                                 {maxIssues: 0});
    const i = report.issues;
    console.log(`${file}: validator ${report.validatorVersion}: ${i.numErrors} errors, ` +
                `${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints`);
    const names = ['error', 'warning', 'info', 'hint'];
    for (const m of i.messages)
      console.log(`  ${names[m.severity]} ${m.code} ${m.pointer || ''}: ${m.message}`);
    if (i.numErrors > 0 || i.numWarnings > 0) failed = true;
  }
  process.exit(failed ? 1 : 0);
})().catch((e) => {
  console.error(e);
  process.exit(1);
});
