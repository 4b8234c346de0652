#!/usr/bin/env Rscript
# ranger (weighted split selection available; here plain) on features exported by `mosearch features`.
# Same protocol as sklearn_peer.py: usage: ranger_peer.R FEATURES.csv HOLDOUT_SUBJECT TREES MTRY
suppressMessages(library(ranger))
args <- commandArgs(trailingOnly = TRUE)
d <- read.csv(args[1], stringsAsFactors = FALSE)
holdout <- args[2]; trees <- as.integer(args[3]); mtry <- as.integer(args[4])
feat <- d[, (which(names(d) == "kind") + 1):ncol(d)]
is_test <- as.character(d$subject) == holdout
train <- data.frame(label = factor(d$label[!is_test]), feat[!is_test, ])
keep <- is_test & d$kind == 2
test <- feat[keep, ]
truth <- d$label[keep]
t0 <- Sys.time()
m <- ranger(label ~ ., data = train, num.trees = trees, mtry = mtry, splitrule = "gini", num.threads = 2, seed = 1)
train_s <- as.numeric(difftime(Sys.time(), t0, units = "secs"))
lat <- numeric(nrow(test)); pred <- character(nrow(test))
for (i in seq_len(nrow(test))) {
  t1 <- Sys.time()
  pred[i] <- as.character(predict(m, test[i, , drop = FALSE], num.threads = 1)$predictions)
  lat[i] <- as.numeric(difftime(Sys.time(), t1, units = "secs")) * 1e6
}
cat(sprintf("ranger: train %.3f s, predict median %.1f us, accuracy %.3f (%d train, %d test, %d features)\n",
            train_s, median(lat), mean(pred == truth), nrow(train), nrow(test), ncol(feat)))
