#!/usr/bin/env node
// Validates a .glb/.gltf file with the Khronos glTF validator (npm package `gltf-validator`)
// and prints one summary line: "errors=N warnings=N infos=N hints=N", then the issues.
// Exit status: 0 when there are no errors, 1 when there are, 2 when the validator is missing.
'use strict';
const fs = require('fs');
const path = require('path');
let validator;
try {
  validator = require('gltf-validator');
} catch (e) {
  // Global installs are not on node's module path by default.
  try {
    const root = require('child_process').execSync('npm root -g').toString().trim();
    validator = require(path.join(root, 'gltf-validator'));
  } catch (e2) {
    console.error('gltf-validator is not installed (npm install -g gltf-validator)');
    process.exit(2);
  }
}
const file = process.argv[2];
if (!file) {
  console.error('usage: validate-gltf.js FILE.glb');
  process.exit(2);
}
const bytes = new Uint8Array(fs.readFileSync(file));
validator
  .validateBytes(bytes, { maxIssues: 200 })
  .then((report) => {
    const i = report.issues;
    console.log(`errors=${i.numErrors} warnings=${i.numWarnings} infos=${i.numInfos} hints=${i.numHints}`);
    for (const m of i.messages) {
      const sev = ['error', 'warning', 'info', 'hint'][m.severity] || m.severity;
      console.log(`${sev} ${m.code} ${m.pointer || ''} ${m.message}`);
    }
    process.exit(i.numErrors > 0 ? 1 : 0);
  })
  .catch((e) => {
    console.error(`validator failed: ${e}`);
    process.exit(1);
  });
