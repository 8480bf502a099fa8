// Starts `bnet lsp` (command and arguments from the settings) over stdio for .bnet files.
"use strict";

const vscode = require("vscode");
const { LanguageClient, TransportKind } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const settings = vscode.workspace.getConfiguration("bnet.server");
  const server = {
    command: settings.get("command", "bnet"),
    args: settings.get("args", ["lsp"]),
    transport: TransportKind.stdio,
  };
  client = new LanguageClient(
    "bnet",
    "bnet language server",
    { run: server, debug: server },
    { documentSelector: [{ scheme: "file", language: "bnet" }] },
  );
  context.subscriptions.push(client);
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
