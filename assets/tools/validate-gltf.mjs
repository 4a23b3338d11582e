#!/usr/bin/env node
// Validates glTF 2.0 files (.glb or .gltf) with the Khronos glTF validator and prints its
// errors, warnings and infos. Exits 1 when any file has errors, 2 on bad usage or unreadable
// input, 0 otherwise.
//
//   npm install -g gltf-validator
//   NODE_PATH="$(npm root -g)" node assets/tools/validate-gltf.mjs FILE.glb [FILE2.gltf ...]
import fs from "node:fs";
import path from "node:path";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
let validator;
try {
  validator = require("gltf-validator");
} catch {
  // A global install is not on the ES module resolution path: look there explicitly.
  const { execSync } = await import("node:child_process");
  const root = execSync("npm root -g").toString().trim();
  validator = require(path.join(root, "gltf-validator"));
}

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error("usage: validate-gltf.mjs FILE.glb|FILE.gltf ...");
  process.exit(2);
}

let failed = false;
for (const file of files) {
  let bytes;
  try {
    bytes = new Uint8Array(fs.readFileSync(file));
  } catch (e) {
    console.error(`${file}: cannot read: ${e.message}`);
    process.exit(2);
  }
  let report;
  try {
    report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 200,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)), (err, data) =>
          err ? reject(err.toString()) : resolve(new Uint8Array(data)),
        );
      }),
    });
  } catch (e) {
    console.log(`${file}: error: not a glTF file: ${e}`);
    failed = true;
    continue;
  }
  const issues = report.issues;
  const severity = ["error", "warning", "info", "hint"];
  for (const m of issues.messages) {
    console.log(`${file}: ${severity[m.severity] ?? m.severity}: ${m.code}: ${m.message} (${m.pointer ?? ""})`);
  }
  console.log(
    `${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ${issues.numInfos} infos, ${issues.numHints} hints` +
      ` (${report.info?.totalTriangleCount ?? "?"} triangles, ${report.info?.totalVertexCount ?? "?"} vertices)`,
  );
  if (issues.numErrors > 0) failed = true;
}
process.exit(failed ? 1 : 0);
