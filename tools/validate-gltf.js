#!/usr/bin/env node
// Validates .glb/.gltf files with the Khronos glTF-Validator; exit 1 if any has errors.
'use strict';
const fs = require('fs');
const validator = require('gltf-validator');

async function main(files) {
  let failed = false;
  for (const file of files) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)));
    const { numErrors, numWarnings, messages } = report.issues;
    console.log(`${file}: ${numErrors} errors, ${numWarnings} warnings`);
    for (const m of messages) if (m.severity === 0) console.log(`  ${m.code} ${m.pointer || ''}: ${m.message}`);
    if (numErrors > 0) failed = true;
  }
  process.exit(failed ? 1 : 0);
}

if (process.argv.length < 3) {
  console.error('usage: validate-gltf.js FILE.glb...');
  process.exit(2);
}
main(process.argv.slice(2)).catch((e) => { console.error(e.message); process.exit(2); });
