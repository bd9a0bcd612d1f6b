// The VS Code client of the sdflang language server: starts `sdflang lsp` (the command of the
// setting sdflang.server.command) for files of the language sdflang, over standard input and output.
"use strict";

const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const [command, ...args] = vscode.workspace.getConfiguration("sdflang").get("server.command", ["sdflang", "lsp"]);
  const server = { command, args };
  client = new LanguageClient(
    "sdflang",
    "sdflang language server",
    { run: server, debug: server },
    { documentSelector: [{ language: "sdflang" }] }
  );
  context.subscriptions.push({ dispose: () => client && client.stop() });
  return client.start().catch((error) => {
    vscode.window.showErrorMessage(
      `sdflang: could not start "${command} ${args.join(" ")}" (${error.message}). ` +
        "Install sdflang (pip install .) or set sdflang.server.command."
    );
  });
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
