#!/usr/bin/env node
// Validates a glTF 2.0 file (.glb or .gltf) with the Khronos glTF-Validator and prints its
// report as JSON on stdout (issues.numErrors, issues.numWarnings, issues.messages...).
//
// The validator is the npm package `gltf-validator`, looked for in $GLTF_VALIDATOR_DIR (a folder
// holding node_modules/gltf-validator), else in target/gltf-validator of the repository:
//     npm install --prefix target/gltf-validator gltf-validator@2.0.0-dev.3.10
// Exit codes: 0 report printed; 2 the file could not be read or validated; 3 the validator is
// not installed.
'use strict';
const fs = require('fs');
const path = require('path');

const dir = process.env.GLTF_VALIDATOR_DIR || path.join(__dirname, '..', 'target', 'gltf-validator');
let validator;
try {
    validator = require(path.join(path.resolve(dir), 'node_modules', 'gltf-validator'));
} catch (e) {
    console.error(`gltf-validator is not installed in ${dir} (npm install --prefix ${dir} gltf-validator)`);
    process.exit(3);
}
const file = process.argv[2];
if (!file) {
    console.error('usage: gltf-validate.cjs FILE.glb');
    process.exit(2);
}
let bytes;
try {
    bytes = new Uint8Array(fs.readFileSync(file));
} catch (e) {
    console.error(`cannot read ${file}: ${e.message}`);
    process.exit(2);
}
validator
    .validateBytes(bytes, { uri: path.basename(file), maxIssues: 200 })
    .then((report) => console.log(JSON.stringify(report, null, 1)))
    .catch((e) => {
        console.error(`cannot validate ${file}: ${e}`);
        process.exit(2);
    });
