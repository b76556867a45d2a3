// Validates a .gltf with the Khronos glTF-Validator (npm gltf-validator).
// Usage: node validate_gltf.js NODE_MODULES_DIR FILE.gltf
// Prints the issue counts and messages; exits 1 if there are errors.
const path = require('path');
const fs = require('fs');
const validator = require(path.join(process.argv[2], 'gltf-validator'));
const file = process.argv[3];
validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {uri: file, maxIssues: 100})
  .then((report) => {
    const i = report.issues;
    console.log(`errors ${i.numErrors} warnings ${i.numWarnings} infos ${i.numInfos} hints ${i.numHints}`);
    for (const m of i.messages) console.log(`${m.severity} ${m.code} ${m.pointer || ''} ${m.message}`);
    process.exit(i.numErrors > 0 ? 1 : 0);
  })
  .catch((e) => { console.log('validator failed: ' + e); process.exit(2); });
