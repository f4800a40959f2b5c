# Published on the knowledge base's ~status/update after every change.
string last_update_client
time last_update_time
